#include "core/progress.h"

#include <cmath>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "gtest/gtest.h"

namespace carnet {
namespace {

TEST(Progress, LineShowsRateAndEta) {
  EXPECT_EQ(Progress::FormatLine("train", 25, 100, 5.0, "batch", "loss 0.5"),
            "train 25/100 5.0 batch/s, ETA 0:00:15 | loss 0.5");
  EXPECT_EQ(Progress::FormatLine("rec", 3600, 3600, 3600.0, "step", ""),
            "rec 3600/3600 1.0 step/s, took 1:00:00");
  EXPECT_EQ(Progress::FormatLine("x", 0, 10, 0.0, "it", ""), "x 0/10 0.0 it/s, ETA ?");
  // An estimate of the items' cost instead of the rate's.
  EXPECT_EQ(Progress::FormatLine("runs", 2, 10, 60.0, "runs", "", 5400.0), "runs 2/10 0.0 runs/s, ETA 1:30:00");
  EXPECT_EQ(Progress::FormatLine("runs", 2, 10, 60.0, "runs", "", std::nan("")), "runs 2/10 0.0 runs/s, ETA ?");
}

TEST(Progress, SetEtaReplacesTheRatesEstimate) {
  ::testing::internal::CaptureStderr();
  {
    Progress p("pool", 4, "runs", 0.0);
    p.SetEta([] { return 125.0; });
    p.Update(1);
    p.Update(4);  // done: no ETA
    p.Finish();
  }
  const std::vector<std::string> lines =
      absl::StrSplit(::testing::internal::GetCapturedStderr(), '\n', absl::SkipEmpty());
  ASSERT_EQ(lines.size(), 3u) << absl::StrJoin(lines, "\n");
  EXPECT_TRUE(absl::StrContains(lines[0], "pool 1/4 ")) << lines[0];
  EXPECT_TRUE(absl::StrContains(lines[0], ", ETA 0:02:05")) << lines[0];
  EXPECT_TRUE(absl::StrContains(lines[1], ", took ")) << lines[1];
  EXPECT_TRUE(absl::StrContains(lines[2], ", took ")) << lines[2];
}

// Under bazel test stderr is a file, not a terminal: with a log interval of
// 0 every update is one plain line, and Finish adds the closing "took" line
// exactly once.
TEST(Progress, WithoutTerminalPrintsOnePlainLinePerUpdateAndOneAtFinish) {
  ::testing::internal::CaptureStderr();
  {
    Progress p("loop", 3, "it", 0.0);
    for (int i = 1; i <= 3; ++i) p.Update(i, absl::StrCat("step ", i));
    p.Finish("done");
    p.Finish("twice");  // ignored
  }
  const std::vector<std::string> lines =
      absl::StrSplit(::testing::internal::GetCapturedStderr(), '\n', absl::SkipEmpty());
  ASSERT_EQ(lines.size(), 4u) << absl::StrJoin(lines, "\n");
  EXPECT_TRUE(absl::StartsWith(lines[0], "loop 1/3 ")) << lines[0];
  EXPECT_TRUE(absl::StrContains(lines[0], " it/s, ETA ")) << lines[0];
  EXPECT_TRUE(absl::EndsWith(lines[1], " | step 2")) << lines[1];
  EXPECT_TRUE(absl::StartsWith(lines[3], "loop 3/3 ")) << lines[3];
  EXPECT_TRUE(absl::StrContains(lines[3], ", took 0:00:00 | done")) << lines[3];
  for (const std::string& line : lines) EXPECT_EQ(line.find('\r'), std::string::npos) << "no redraws in a log";
}

TEST(Progress, LongIntervalPrintsOnlyTheClosingLine) {
  ::testing::internal::CaptureStderr();
  {
    Progress p("quiet", 100, "batch", 3600.0);
    for (int i = 1; i <= 100; ++i) p.Update(i);
    p.Finish();
  }
  EXPECT_EQ(::testing::internal::GetCapturedStderr().substr(0, 12), "quiet 100/10");
}

// A tail that costs something to build is built only for the lines printed.
TEST(Progress, ALazyTailIsBuiltOnlyForPrintedLines) {
  ::testing::internal::CaptureStderr();
  int built = 0;
  {
    Progress p("lazy", 100, "it", 3600.0);
    for (int i = 1; i <= 100; ++i) p.Update(i, [&] { return absl::StrCat("tail ", ++built); });
    p.Finish();
  }
  ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(built, 0);
  ::testing::internal::CaptureStderr();
  {
    Progress p("eager", 3, "it", 0.0);
    for (int i = 1; i <= 3; ++i) p.Update(i, [&] { return absl::StrCat("tail ", ++built); });
  }
  EXPECT_TRUE(absl::StrContains(::testing::internal::GetCapturedStderr(), "eager 3/3 "));
  EXPECT_EQ(built, 3);
}

}  // namespace
}  // namespace carnet
