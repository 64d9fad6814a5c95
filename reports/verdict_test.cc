#include "reports/verdict.h"

#include <cmath>

#include "gtest/gtest.h"

namespace carnet::reports {
namespace {

// Per-seed samples built so that each outcome must come out. Expected
// numbers: reports/testdata/independent_stats.py (independent of stats.cc).
std::vector<SeededValue> Seeded(const std::vector<double>& values, uint64_t first_seed = 100) {
  std::vector<SeededValue> out;
  for (size_t i = 0; i < values.size(); ++i) out.push_back({first_seed + i, values[i]});
  return out;
}

// a - b = {6.7, 3.1, 9.2, 4.4, 7.8}: 95% t CI [+3.16, +9.32], 90% [+3.87, +8.61].
const std::vector<double> kHigh = {78.2, 75.9, 80.1, 77.4, 79.0};
const std::vector<double> kLow = {71.5, 72.8, 70.9, 73.0, 71.2};
// a - b = {2, -3, 4, -1, 1}: mean 0.6, sd sqrt(7.3), se 1.2083; 95% CI
// 0.6 +- 2.7764 x 1.2083 = [-2.75, +3.95]; 90% CI 0.6 +- 2.1318 x 1.2083 = [-1.98, +3.18].
const std::vector<double> kNoisyA = {77.0, 74.0, 79.0, 75.0, 76.5};
const std::vector<double> kNoisyB = {75.0, 77.0, 75.0, 76.0, 75.5};
// a - b = {0.3, -0.5, 0.8, 0.1, -0.2}: 90% CI [-0.37, +0.57].
const std::vector<double> kCloseA = {76.3, 77.9, 75.2, 78.1, 76.6};
const std::vector<double> kCloseB = {76.0, 78.4, 74.4, 78.0, 76.8};

Comparison Paired(const std::vector<double>& a, const std::vector<double>& b) {
  auto c = CompareBySeed(Seeded(a), Seeded(b), kBootstrapSeed);
  EXPECT_TRUE(c.ok()) << c.status();
  EXPECT_TRUE(c->paired);
  return *c;
}

TEST(VerdictTest, SuperiorityReproduced) {
  const Comparison c = Paired(kHigh, kLow);
  EXPECT_NEAR(c.ci95.low, 3.1575206712, 1e-8);
  EXPECT_NEAR(c.ci95.high, 9.3224793288, 1e-8);
  EXPECT_EQ(Decide(ClaimKind::kGreater, 0, c), Verdict::kReproduced);
  EXPECT_EQ(Decide(ClaimKind::kLess, 0, Paired(kLow, kHigh)), Verdict::kReproduced);
  EXPECT_EQ(VerdictLabel(Verdict::kReproduced, ""), "reproduced");
}

// The 95% interval [-2.75, +3.95] holds 0: whether that says "not
// reproduced" depends on the paper's effect. R 4.2.2 gives the exact values
// (reports/testdata/independent_power.R).
TEST(VerdictTest, AnIntervalHoldingZeroIsInconclusiveUnlessItExcludesThePaper) {
  const Comparison c = Paired(kNoisyA, kNoisyB);
  EXPECT_LT(c.ci95.low, 0);
  EXPECT_GT(c.ci95.high, 0);
  // No effect given, or one the interval still holds: the data cannot decide.
  EXPECT_EQ(Decide(ClaimKind::kGreater, 0, c), Verdict::kInconclusive);
  EXPECT_EQ(Decide(ClaimKind::kGreater, 0, c, 2.5), Verdict::kInconclusive);
  EXPECT_EQ(Decide(ClaimKind::kLess, 0, c, -2.5), Verdict::kInconclusive);
  // An effect beyond the interval is ruled out.
  EXPECT_EQ(Decide(ClaimKind::kGreater, 0, c, 5.0), Verdict::kNotReproduced);
  EXPECT_EQ(Decide(ClaimKind::kLess, 0, c, -3.0), Verdict::kNotReproduced);
  // Exact (noncentral t) detectable effect and power: R's values.
  EXPECT_NEAR(c.mde80, 4.54450554982414, 1e-7);
  const PowerAt at = PowerAtEffect(c, 2.5);
  EXPECT_NEAR(at.power, 0.354732093560531, 1e-7);
  EXPECT_EQ(at.seeds_for_80, 12);  // R: ceiling(power.t.test(delta = 2.5, sd = sd(a - b), power = 0.8)$n)
  EXPECT_TRUE(std::isnan(PowerAtEffect(c, std::nan("")).power));
  EXPECT_EQ(VerdictLabel(Verdict::kNotReproduced, ""), "not reproduced");
  EXPECT_EQ(VerdictLabel(Verdict::kInconclusive, ""), "inconclusive");
}

TEST(VerdictTest, SuperiorityContradicted) {
  const Comparison c = Paired(kLow, kHigh);
  EXPECT_EQ(Decide(ClaimKind::kGreater, 0, c), Verdict::kContradicted);
  EXPECT_EQ(Decide(ClaimKind::kLess, 0, Paired(kHigh, kLow)), Verdict::kContradicted);
  EXPECT_EQ(VerdictLabel(Verdict::kContradicted, ""), "contradicted");
}

TEST(VerdictTest, EquivalenceReproduced) {
  const Comparison c = Paired(kCloseA, kCloseB);
  EXPECT_NEAR(c.ci90.low, -0.3719044027, 1e-8);
  EXPECT_NEAR(c.ci90.high, 0.5719044027, 1e-8);
  // TOST, margin 2: max(P(T4 >= (0.1 + 2) / 0.221359), P(T4 <= (0.1 - 2) / 0.221359)) = 0.00050604.
  EXPECT_NEAR(TostP(c, 2.0), 0.0005060430, 1e-9);
  EXPECT_EQ(Decide(ClaimKind::kNoGain, 2.0, c), Verdict::kEquivalent);
  EXPECT_NEAR(ClaimP(ClaimKind::kNoGain, 2.0, c), 0.0005060430, 1e-9);
  EXPECT_EQ(VerdictLabel(Verdict::kEquivalent, "2.00 points"), "reproduced (equivalent within ±2.00 points)");
  // A margin inside the interval cannot be shown.
  EXPECT_EQ(Decide(ClaimKind::kNoGain, 0.5, c), Verdict::kInconclusive);
}

TEST(VerdictTest, EquivalenceInconclusive) {
  const Comparison c = Paired(kNoisyA, kNoisyB);
  EXPECT_GT(c.ci90.low, -2.0);
  EXPECT_GT(c.ci90.high, 2.0);
  EXPECT_EQ(Decide(ClaimKind::kNoGain, 2.0, c), Verdict::kInconclusive);
  EXPECT_GT(TostP(c, 2.0), 0.05);
  EXPECT_EQ(VerdictLabel(Verdict::kInconclusive, "2.00 points"), "inconclusive");
  // What 5 such seeds could show were there no difference: R (reports/testdata/independent_tost_power.R).
  const PowerAt at = PowerToShowEquivalence(c, 2.0);
  EXPECT_EQ(at.effect, 0);
  EXPECT_NEAR(at.power, 0.104036444454106, 1e-7);
  EXPECT_EQ(at.seeds_for_80, 18);
  EXPECT_TRUE(std::isnan(PowerToShowEquivalence(Comparison{}, 2.0).power));  // untested
}

TEST(VerdictTest, EquivalenceContradicted) {
  // d = 6.24, se 1.1102252, 4 df: P(T4 >= (6.24 - 2) / 1.1102252) = P(T4 >= 3.81905) = 0.0093968.
  const Comparison c = Paired(kHigh, kLow);
  EXPECT_NEAR(BeyondMarginP(c, 2.0), 0.0093968, 1e-6);
  EXPECT_NEAR(ClaimP(ClaimKind::kNoGain, 2.0, c), BeyondMarginP(c, 2.0), 0);
  EXPECT_NEAR(BeyondMarginP(Paired(kLow, kHigh), 2.0), 0.0093968, 1e-6);
  EXPECT_EQ(Decide(ClaimKind::kNoGain, 2.0, Paired(kHigh, kLow)), Verdict::kNotEquivalent);
  EXPECT_EQ(Decide(ClaimKind::kNoGain, 2.0, Paired(kLow, kHigh)), Verdict::kNotEquivalent);  // a loss beyond m
  EXPECT_EQ(VerdictLabel(Verdict::kNotEquivalent, "2.00 points"), "contradicted (a difference larger than 2.00 points)");
  EXPECT_TRUE(VerdictRestsOnSignificance(Verdict::kNotEquivalent));
  EXPECT_FALSE(VerdictRestsOnSignificance(Verdict::kInconclusive));
  EXPECT_FALSE(VerdictRestsOnSignificance(Verdict::kNotReproduced));
}

TEST(VerdictTest, DifferentSeedsAreComparedWithWelch) {
  auto c = CompareBySeed(Seeded(kHigh, 100), Seeded(kLow, 200), kBootstrapSeed);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_FALSE(c->paired);
  EXPECT_NEAR(c->test.df, 6.5574786547, 1e-8);
  EXPECT_NEAR(c->ci95.low, 4.2474487774, 1e-7);
  EXPECT_NEAR(c->ci95.high, 8.2325512226, 1e-7);
  EXPECT_NEAR(c->mde80, 2.74970159160139, 1e-7);  // R, noncentral t at Welch's df
  // The same values paired by seed.
  const Comparison paired = Paired(kHigh, kLow);
  EXPECT_NEAR(paired.mde80, 4.17562310430419, 1e-7);
  EXPECT_NEAR(paired.test.p, 0.0049265627, 1e-8);
}

TEST(VerdictTest, PairedBootstrapResamplesTheDifferences) {
  // The bootstrap of d = {6.7, 3.1, 9.2, 4.4, 7.8} (stats_test checks it
  // against the independent values [4.32, 8.14]).
  const Comparison c = Paired(kHigh, kLow);
  EXPECT_NEAR(c.bootstrap95.low, 4.32, 1e-9);
  EXPECT_NEAR(c.bootstrap95.high, 8.14, 1e-9);
}

TEST(VerdictTest, OneRunPerSideCannotBeTested) {
  auto c = CompareBySeed(Seeded({77.0}), Seeded({71.0}), kBootstrapSeed);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_FALSE(c->tested);
  EXPECT_EQ(c->test.diff, 6.0);
  EXPECT_EQ(Decide(ClaimKind::kGreater, 0, *c), Verdict::kUntestable);
  EXPECT_TRUE(std::isnan(ClaimP(ClaimKind::kGreater, 0, *c)));
  EXPECT_EQ(VerdictLabel(Verdict::kNotAssessed, "", "smoke profile"), "not assessed (smoke profile)");
}

TEST(VerdictTest, ParsesClaimKinds) {
  EXPECT_EQ(*ParseClaimKind("no_gain"), ClaimKind::kNoGain);
  EXPECT_EQ(ClaimKindName(ClaimKind::kLess), "less");
  EXPECT_FALSE(ParseClaimKind("bigger").ok());
}

}  // namespace
}  // namespace carnet::reports
