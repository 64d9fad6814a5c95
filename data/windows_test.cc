#include "data/windows.h"

#include "gtest/gtest.h"

namespace carnet::data {
namespace {

TEST(WindowsTest, CountsAndBoundsByHand) {
  const WindowSpec spec;  // 5 frames, delta 4: a window spans 17 steps
  EXPECT_EQ(WindowsInLog(16, spec), 0);
  EXPECT_EQ(WindowsInLog(17, spec), 1);
  EXPECT_EQ(WindowsInLog(20, spec), 4);
  EXPECT_EQ(WindowsInLog(0, spec), 0);
  EXPECT_EQ(WindowsInLog(3, {1, 4}), 3);
  EXPECT_EQ(WindowsInLog(10, {3, 1}), 8);
}

TEST(WindowsTest, SlideByOneAndNeverCrossALog) {
  // Logs of 20, 10 (too short) and 18 steps; logs listed out of order.
  const std::vector<int64_t> lengths = {20, 10, 18};
  auto w = MakeWindows(lengths, {2, 0, 1}, {}, /*camera=*/0);
  ASSERT_TRUE(w.ok());
  ASSERT_EQ(w->size(), 2u + 4u);
  EXPECT_EQ((*w)[0], (Window{2, 0, 0}));
  EXPECT_EQ((*w)[1], (Window{2, 0, 1}));
  EXPECT_EQ((*w)[2], (Window{0, 0, 0}));
  EXPECT_EQ((*w)[5], (Window{0, 0, 3}));
  // Last window of log 0: steps 3, 7, 11, 15, 19 = the log's last step.
  const WindowSpec spec;
  EXPECT_EQ(FrameStep((*w)[5], spec, 0), 3);
  EXPECT_EQ(FrameStep((*w)[5], spec, 3), 15);  // "p"
  EXPECT_EQ(FrameStep((*w)[5], spec, 4), 19);  // label frame
  for (const Window& x : *w) EXPECT_LT(FrameStep(x, spec, 4), lengths[x.log]);
}

TEST(WindowsTest, ParametersChangeSpacing) {
  auto w = MakeWindows({6}, {0}, {3, 2}, 1);
  ASSERT_TRUE(w.ok());
  ASSERT_EQ(w->size(), 2u);  // steps {0,2,4} and {1,3,5}
  EXPECT_EQ(FrameStep((*w)[1], {3, 2}, 2), 5);
  EXPECT_EQ((*w)[1].camera, 1);
  EXPECT_FALSE(MakeWindows({6}, {0}, {0, 4}, 0).ok());
  EXPECT_FALSE(MakeWindows({6}, {0}, {5, 0}, 0).ok());
  EXPECT_FALSE(MakeWindows({6}, {1}, {}, 0).ok());
}

TEST(WindowsTest, SingleFramesFromAllCameras) {
  auto f = MakeSingleFrames({2, 3}, {1}, {0, 1, 2, 3});
  ASSERT_TRUE(f.ok());
  ASSERT_EQ(f->size(), 12u);
  EXPECT_EQ((*f)[0], (Window{1, 0, 0}));
  EXPECT_EQ((*f)[3], (Window{1, 3, 0}));
  EXPECT_EQ((*f)[4], (Window{1, 0, 1}));
  EXPECT_EQ((*f)[11], (Window{1, 3, 2}));
}

}  // namespace
}  // namespace carnet::data
