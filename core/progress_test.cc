#include "core/progress.h"

#include "gtest/gtest.h"

namespace carnet {
namespace {

TEST(Progress, LineShowsRateAndEta) {
  EXPECT_EQ(Progress::FormatLine("train", 25, 100, 5.0, "batch", "loss 0.5"),
            "train 25/100 5.0 batch/s, ETA 0:00:15 | loss 0.5");
  EXPECT_EQ(Progress::FormatLine("rec", 3600, 3600, 3600.0, "step", ""),
            "rec 3600/3600 1.0 step/s, took 1:00:00");
  EXPECT_EQ(Progress::FormatLine("x", 0, 10, 0.0, "it", ""), "x 0/10 0.0 it/s, ETA ?");
}

TEST(Progress, UpdatesWithoutTerminalDoNotCrash) {
  Progress p("loop", 3, "it", 0.0);
  for (int i = 1; i <= 3; ++i) p.Update(i, "ok");
  p.Finish();
}

}  // namespace
}  // namespace carnet
