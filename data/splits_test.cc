#include "data/splits.h"

#include <cstdlib>
#include <set>

#include "absl/strings/str_cat.h"
#include "core/testing.h"
#include "data/permutation.h"
#include "data/synthetic.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"

namespace carnet::data {
namespace {

TEST(SplitsTest, SeventyFifteenFifteenByLog) {
  auto s = SplitLogs(20, 99);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->train.size(), 14u);
  EXPECT_EQ(s->val.size(), 3u);
  EXPECT_EQ(s->test.size(), 3u);
  std::set<int> all;
  for (const auto* v : {&s->train, &s->val, &s->test}) all.insert(v->begin(), v->end());
  EXPECT_EQ(all.size(), 20u);  // disjoint and complete
  EXPECT_TRUE(std::is_sorted(s->val.begin(), s->val.end()));
}

TEST(SplitsTest, SeededAndPinned) {
  auto a = SplitLogs(10, 5), b = SplitLogs(10, 5), c = SplitLogs(10, 6);
  EXPECT_EQ(a->val, b->val);
  EXPECT_EQ(a->test, b->test);
  EXPECT_TRUE(a->val != c->val || a->test != c->test);
  // Hand-checked from SeededPermutation(10, 5): its first two entries go to
  // val, the next two to test.
  const std::vector<int64_t> order = SeededPermutation(10, 5);
  EXPECT_EQ(a->val, (std::vector<int>{static_cast<int>(std::min(order[0], order[1])),
                                      static_cast<int>(std::max(order[0], order[1]))}));
  EXPECT_EQ(a->test.size(), 2u);  // round(1.5) = 2
}

TEST(SplitsTest, SmallCounts) {
  auto three = SplitLogs(3, 1);
  EXPECT_EQ(three->train.size(), 1u);
  EXPECT_EQ(three->val.size(), 1u);
  EXPECT_EQ(three->test.size(), 1u);
  auto one = SplitLogs(1, 1);
  EXPECT_EQ(one->train.size(), 1u);
  EXPECT_TRUE(one->val.empty());
  auto none = SplitLogs(0, 1);
  EXPECT_TRUE(none->train.empty());
  EXPECT_FALSE(SplitLogs(10, 1, {0.5, 0.2, 0.2}).ok());
  EXPECT_FALSE(SplitLogs(10, 1, {1.2, -0.1, -0.1}).ok());
  auto all_train = SplitLogs(4, 1, {1.0, 0.0, 0.0});
  EXPECT_EQ(all_train->train.size(), 4u);
}

TEST(SplitsTest, SummaryCountsWindowsAndClasses) {
  const std::string dir = TestTempDir("splits_summary");
  SyntheticOptions o;
  o.num_logs = 3;
  o.steps_per_log = 30;
  o.width = o.height = 4;
  o.writer.overwrite = true;
  ASSERT_TRUE(WriteSyntheticDataset(dir, o).ok());
  auto ds = Dataset::Open(dir);
  ASSERT_TRUE(ds.ok());
  auto summary = SummarizeSplit(**ds, "train", {0, 2}, {}, {});
  ASSERT_TRUE(summary.ok()) << summary.status();
  EXPECT_EQ(summary->num_logs, 2);
  EXPECT_EQ(summary->num_steps, 60);
  EXPECT_EQ(summary->num_windows, 2 * (30 - 16));
  // The histogram counts the classes of steps 16..29 of each log.
  std::array<int64_t, kNumActionClasses> expected{};
  for (int log : {0, 2}) {
    for (int t = 16; t < 30; ++t) {
      float s[4];
      ASSERT_TRUE((*ds)->ReadSensors(log, t, s).ok());
      ++expected[ActionClass(s[0], s[1], s[2])];
    }
  }
  EXPECT_EQ(summary->window_classes, expected);
  int64_t total = 0;
  for (int64_t c : summary->window_classes) total += c;
  EXPECT_EQ(total, 28);
  const auto j = nlohmann::json::parse(SplitSummariesToJson({*summary}));
  EXPECT_EQ(j["train"]["windows"], 28);
  EXPECT_EQ(j["train"]["window_action_classes"].size(), 9u);
}

}  // namespace
}  // namespace carnet::data
