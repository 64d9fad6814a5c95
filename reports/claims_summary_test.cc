#include "reports/claims_summary.h"

#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"

namespace carnet::reports {
namespace {

// Expected numbers: reports/testdata/independent_stats.py.
const std::vector<double> kHigh = {78.2, 75.9, 80.1, 77.4, 79.0};
const std::vector<double> kLow = {71.5, 72.8, 70.9, 73.0, 71.2};
const std::vector<double> kNoisyA = {77.0, 74.0, 79.0, 75.0, 76.5};
const std::vector<double> kNoisyB = {75.0, 77.0, 75.0, 76.0, 75.5};
const std::vector<double> kCloseA = {76.3, 77.9, 75.2, 78.1, 76.6};
const std::vector<double> kCloseB = {76.0, 78.4, 74.4, 78.0, 76.8};

const char kBeats[] = "CARNet-128 beats World Models on simulated imitation accuracy (about +6 points)";
const char kNoGain[] = "latent 256 gives no noticeable gain over 128 on simulated data";

SummaryEntry Entry(const std::string& experiment, const std::string& claim, ClaimKind kind,
                   const std::vector<double>& a, const std::vector<double>& b, const std::string& not_assessed = "") {
  SummaryEntry e;
  e.experiment = experiment;
  e.profile = "cpu";
  e.metric = "metrics.val_accuracy";
  ClaimResult& r = e.result;
  r.test.claim = claim;
  r.test.kind = kind;
  r.test.a = "x";
  r.test.b = "y";
  if (kind == ClaimKind::kNoGain) {
    r.test.margin = 2;
    r.test.margin_why = "why";
  }
  r.table = experiment;
  r.a_model = "X";
  r.b_model = "Y";
  r.unit = "points";
  auto c = ComparePaired(a, b, kBootstrapSeed);
  EXPECT_TRUE(c.ok()) << c.status();
  r.comparison = *c;
  AssessClaim(r, not_assessed);
  return e;
}

TEST(ClaimsSummaryTest, HolmOverTheFamilyAndPoolingOfARepeatedComparison) {
  // Family p: paired t 0.0049266 (exp_a), paired t 0.6455 (exp_b), TOST
  // 0.00050604 (exp_a). Holm: 0.00050604 x 3 = 0.0015, 0.0049266 x 2 =
  // 0.0099, 0.6455 x 1 = 0.6455.
  const std::vector<SummaryEntry> entries = {Entry("exp_a", kBeats, ClaimKind::kGreater, kHigh, kLow),
                                             Entry("exp_b", kBeats, ClaimKind::kGreater, kNoisyA, kNoisyB),
                                             Entry("exp_a", kNoGain, ClaimKind::kNoGain, kCloseA, kCloseB)};
  auto md = ClaimsSummaryMarkdown(entries, "this tree");
  ASSERT_TRUE(md.ok()) << md.status();
  EXPECT_NE(md->find("Holm's adjustment is over the 3 distinct assessed tests of this tree"), std::string::npos) << *md;
  EXPECT_NE(md->find(absl::StrCat("| ", kBeats, " | exp_a / exp_a | +6.24 points | paired, 5 seeds | 0.0049 | 0.0099 | "
                                  "reproduced |")),
            std::string::npos)
      << *md;
  // Its interval [-2.75, +3.95] holds 0, and no paper effect is given here.
  EXPECT_NE(md->find(absl::StrCat("| ", kBeats, " | exp_b / exp_b | +0.60 points | paired, 5 seeds | 0.6455 | 0.6455 | "
                                  "inconclusive |")),
            std::string::npos)
      << *md;
  EXPECT_NE(md->find(absl::StrCat("| ", kNoGain, " | exp_a / exp_a | +0.10 points | paired, 5 seeds | 0.0005 | 0.0015 | "
                                  "reproduced (equivalent within ±2.00 points) |")),
            std::string::npos)
      << *md;
  // The 10 per-seed differences together: mean 3.42, se 1.21736, t = 2.8094
  // on 9 df, p = 0.0204, 95% CI [+0.67, +6.17].
  EXPECT_NE(md->find("### The same comparison in several experiments"), std::string::npos) << *md;
  EXPECT_NE(md->find(absl::StrCat("- ", kBeats, " (metric `metrics.val_accuracy`, profile `cpu`) is tested in 2 "
                                  "experiments: exp_a (reproduced: X - Y = +6.24 points")),
            std::string::npos)
      << *md;
  EXPECT_NE(md->find("  **Pooled, reproduced**: X - Y = +3.42 points, paired by seed (10 seeds, both sides run with "
                     "each), 95% CI [+0.67, +6.17]"),
            std::string::npos)
      << *md;
  EXPECT_NE(md->find("paired t = 2.81, df = 9, p = 0.0204"), std::string::npos) << *md;
}

TEST(ClaimsSummaryTest, TheSameRunsInTwoExperimentsAreOneTest) {
  // exp_b ran exp_a's runs (suite-wide seeds, stages trained once): one
  // comparison, once in Holm's family (p 0.0049266, not doubled), nothing to pool.
  const std::vector<SummaryEntry> entries = {Entry("exp_a", kBeats, ClaimKind::kGreater, kHigh, kLow),
                                             Entry("exp_b", kBeats, ClaimKind::kGreater, kHigh, kLow)};
  auto md = ClaimsSummaryMarkdown(entries, "this tree");
  ASSERT_TRUE(md.ok()) << md.status();
  EXPECT_NE(md->find("Holm's adjustment is over the 1 distinct assessed test of this tree"), std::string::npos) << *md;
  EXPECT_NE(md->find(absl::StrCat("| ", kBeats, " | exp_b / exp_b | +6.24 points | paired, 5 seeds | 0.0049 | 0.0049 | "
                                  "reproduced |")),
            std::string::npos)
      << *md;
  EXPECT_EQ(md->find("**Pooled, "), std::string::npos) << *md;
  EXPECT_NE(md->find("is listed by 2 experiments (exp_a, exp_b) on the same runs: one test, counted once in the Holm "
                     "family, and nothing to pool."),
            std::string::npos)
      << *md;
  // A partly shared comparison (one pair in common) pools the distinct pairs.
  std::vector<double> other_a = kHigh, other_b = kLow;
  other_a[0] += 1;
  const std::vector<SummaryEntry> partly = {Entry("exp_a", kBeats, ClaimKind::kGreater, kHigh, kLow),
                                            Entry("exp_b", kBeats, ClaimKind::kGreater, other_a, other_b)};
  auto pooled_md = ClaimsSummaryMarkdown(partly, "this tree");
  ASSERT_TRUE(pooled_md.ok());
  const size_t pooled = pooled_md->find("**Pooled, ");
  ASSERT_NE(pooled, std::string::npos) << *pooled_md;
  EXPECT_NE(pooled_md->find("paired by seed (6 seeds,", pooled), std::string::npos) << pooled_md->substr(pooled);
}

TEST(ClaimsSummaryTest, SaysWhenAVerdictWouldNotSurviveHolm) {
  // 0.0049266 alone survives; with four more tests at p = 0.6455 it becomes
  // 0.0049266 x 5 = 0.0246, still < 0.05; with ten of them (11 tests) 0.0542: not after Holm.
  std::vector<SummaryEntry> entries = {Entry("a", kBeats, ClaimKind::kGreater, kHigh, kLow)};
  // Ten distinct comparisons (identical runs would be one test), each p ~0.6455.
  for (int i = 0; i < 10; ++i) {
    std::vector<double> b = kNoisyB;
    b[0] += 1e-6 * (i + 1);
    entries.push_back(Entry(absl::StrCat("b", i), kBeats, ClaimKind::kGreater, kNoisyA, b));
  }
  auto md = ClaimsSummaryMarkdown(entries, "this tree");
  ASSERT_TRUE(md.ok()) << md.status();
  EXPECT_NE(md->find("| 0.0049 | 0.0542 | reproduced (not after Holm) |"), std::string::npos) << *md;
}

TEST(ClaimsSummaryTest, UnassessedClaimsAreOutsideTheFamily) {
  const std::vector<SummaryEntry> entries = {Entry("a", kBeats, ClaimKind::kGreater, kHigh, kLow, "smoke profile")};
  auto md = ClaimsSummaryMarkdown(entries, "this experiment");
  ASSERT_TRUE(md.ok()) << md.status();
  EXPECT_NE(md->find("1 claim test in this experiment. None is assessed (see each line): the table lists the "
                     "differences only."),
            std::string::npos)
      << *md;
  EXPECT_NE(md->find("| paired, 5 seeds | - | - | not assessed (smoke profile) |"), std::string::npos) << *md;
  EXPECT_TRUE(ClaimsSummaryMarkdown({}, "x")->empty());
}

}  // namespace
}  // namespace carnet::reports
