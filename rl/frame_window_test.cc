#include "rl/frame_window.h"

#include <vector>

#include "gtest/gtest.h"

namespace carnet::rl {
namespace {

// Step k's frame is two bytes {k, 100 + k}, its sensors {k, -k}, and the
// action taken at step k is k % 9.
class FrameWindowTest : public ::testing::Test {
 protected:
  std::vector<uint8_t> Frame(int k) { return {static_cast<uint8_t>(k), static_cast<uint8_t>(100 + k)}; }
  std::vector<float> Sensors(int k) { return {static_cast<float>(k), static_cast<float>(-k)}; }
  // Runs an episode up to step `last`.
  void RunTo(FrameWindow& w, int last) {
    w.Reset(Frame(0).data(), Sensors(0));
    for (int k = 1; k <= last; ++k) w.Push((k - 1) % 9, Frame(k).data(), Sensors(k));
  }
  // Checks the window of steps `expected` (frames, sensors) and `actions`.
  void Expect(const FrameWindow& w, const std::vector<int64_t>& expected, const std::vector<int>& actions) {
    EXPECT_EQ(w.WindowSteps(), expected);
    std::vector<uint8_t> frames(expected.size() * 2);
    w.Frames(frames.data());
    const std::vector<float> sensors = w.Sensors();
    for (size_t i = 0; i < expected.size(); ++i) {
      EXPECT_EQ(frames[2 * i], expected[i]);
      EXPECT_EQ(frames[2 * i + 1], 100 + expected[i]);
      EXPECT_EQ(sensors[2 * i], expected[i]);
      EXPECT_EQ(sensors[2 * i + 1], -expected[i]);
    }
    EXPECT_EQ(w.Actions(), actions);
  }
};

TEST_F(FrameWindowTest, PadsTheEpisodeStartWithTheFirstStep) {
  FrameWindow w(FrameWindowConfig{}, 2, 2);
  RunTo(w, 0);
  Expect(w, {0, 0, 0, 0, 0}, {-1, -1, -1, -1});
  RunTo(w, 5);  // steps -11, -7, -3, 1, 5 -> 0, 0, 0, 1, 5; only step 1 had an action
  Expect(w, {0, 0, 0, 1, 5}, {-1, -1, -1, 1});
}

TEST_F(FrameWindowTest, SpacesFramesDeltaStepsApart) {
  FrameWindow w(FrameWindowConfig{}, 2, 2);
  RunTo(w, 16);
  Expect(w, {0, 4, 8, 12, 16}, {0, 4, 8, 3});
  RunTo(w, 40);  // the ring (17 steps) has wrapped twice
  Expect(w, {24, 28, 32, 36, 40}, {24 % 9, 28 % 9, 32 % 9, 36 % 9});
}

TEST_F(FrameWindowTest, ResetForgetsThePreviousEpisode) {
  FrameWindow w(FrameWindowConfig{}, 2, 2);
  RunTo(w, 30);
  w.Reset(Frame(7).data(), Sensors(7));
  EXPECT_EQ(w.step(), 0);
  std::vector<uint8_t> frames(10);
  w.Frames(frames.data());
  for (int i = 0; i < 5; ++i) EXPECT_EQ(frames[2 * i], 7);
  EXPECT_EQ(w.Actions(), (std::vector<int>{-1, -1, -1, -1}));
}

TEST_F(FrameWindowTest, OtherLengthsAndSpacings) {
  FrameWindow w(FrameWindowConfig{3, 1}, 2, 2);  // consecutive frames
  RunTo(w, 6);
  Expect(w, {4, 5, 6}, {4, 5});
}

}  // namespace
}  // namespace carnet::rl
