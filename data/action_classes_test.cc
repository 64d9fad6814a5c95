#include "data/action_classes.h"

#include <cmath>

#include "gtest/gtest.h"

namespace carnet::data {
namespace {

TEST(ActionClassesTest, SteerEdges) {
  EXPECT_EQ(SteerClass(-1.0f), 0);
  EXPECT_EQ(SteerClass(std::nextafter(-0.05f, -1.0f)), 0);
  EXPECT_EQ(SteerClass(-0.05f), 1);  // the threshold itself is straight
  EXPECT_EQ(SteerClass(0.0f), 1);
  EXPECT_EQ(SteerClass(0.05f), 1);
  EXPECT_EQ(SteerClass(std::nextafter(0.05f, 1.0f)), 2);
  EXPECT_EQ(SteerClass(1.0f), 2);
}

TEST(ActionClassesTest, AccelerationEdges) {
  EXPECT_EQ(AccelerationClass(0.0f, 1.0f), 0);
  EXPECT_EQ(AccelerationClass(1.0f, 1e-6f), 0);  // any brake wins over throttle
  EXPECT_EQ(AccelerationClass(1e-6f, 0.0f), 1);  // smallest throttle: partial
  EXPECT_EQ(AccelerationClass(0.5f, 0.0f), 1);   // 0.5 is still partial
  EXPECT_EQ(AccelerationClass(std::nextafter(0.5f, 1.0f), 0.0f), 2);
  EXPECT_EQ(AccelerationClass(1.0f, 0.0f), 2);
  EXPECT_EQ(AccelerationClass(0.0f, 0.0f), 1);  // coasting
  ActionClassOptions quirk;
  quirk.coasting_as_braking = true;
  EXPECT_EQ(AccelerationClass(0.0f, 0.0f, quirk), 0);
  EXPECT_EQ(AccelerationClass(0.3f, 0.0f, quirk), 1);  // the quirk only changes coasting
  EXPECT_EQ(AccelerationClass(0.0f, 0.2f, quirk), 0);
}

TEST(ActionClassesTest, ClassIsAccTimesThreePlusSteer) {
  EXPECT_EQ(ActionClass(0.0f, -0.3f, 0.5f), 0);
  EXPECT_EQ(ActionClass(0.0f, 0.3f, 0.5f), 2);
  EXPECT_EQ(ActionClass(0.0f, 0.0f, 0.0f), 4);
  EXPECT_EQ(ActionClass(1.0f, -0.3f, 0.0f), 6);
  EXPECT_EQ(ActionClass(1.0f, 0.3f, 0.0f), 8);
}

// SPEC 4 maps action i to acc = [-3,0,3][i/3], steer = [-0.2,0,0.2][i%3];
// acc > 0 -> throttle clip(acc/3), else brake clip(-acc/8). Classifying those
// controls gives i back.
TEST(ActionClassesTest, InvertsTheRlActionMapping) {
  for (int i = 0; i < kNumActionClasses; ++i) {
    const float acc = std::vector<float>{-3.f, 0.f, 3.f}[i / 3];
    const float steer = std::vector<float>{-0.2f, 0.f, 0.2f}[i % 3];
    const float throttle = acc > 0 ? std::min(1.0f, acc / 3) : 0.0f;
    const float brake = acc > 0 ? 0.0f : std::min(1.0f, -acc / 8);
    EXPECT_EQ(ActionClass(throttle, steer, brake), i);
  }
}

// The Udacity quantised levels (SPEC 2.3): 0 coasting, 0.5 partial, 1 full.
TEST(ActionClassesTest, UdacityQuantisedLevels) {
  EXPECT_EQ(AccelerationClass(0.0f, 0.0f), 1);
  EXPECT_EQ(AccelerationClass(0.5f, 0.0f), 1);
  EXPECT_EQ(AccelerationClass(1.0f, 0.0f), 2);
  EXPECT_EQ(AccelerationClass(0.5f, 1.0f), 0);
}

}  // namespace
}  // namespace carnet::data
