#include "reports/stats.h"

#include <cmath>
#include <random>

#include "gtest/gtest.h"

namespace carnet::reports {
namespace {

TEST(StatsTest, MeanAndSampleStd) {
  const std::vector<double> v = {2, 4, 4, 4, 5, 5, 7, 9};
  EXPECT_DOUBLE_EQ(Mean(v), 5.0);
  EXPECT_NEAR(SampleStd(v), std::sqrt(32.0 / 7.0), 1e-12);
  EXPECT_TRUE(std::isnan(SampleStd({3.0})));
  EXPECT_TRUE(std::isnan(Mean({})));
}

TEST(StatsTest, QuantileInterpolatesLikeRType7) {
  const std::vector<double> v = {1, 2, 3, 4};
  EXPECT_DOUBLE_EQ(Quantile(v, 0.25), 1.75);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(Quantile(v, 1.0), 4.0);
}

TEST(StatsTest, IncompleteBetaClosedForms) {
  for (double x : {0.05, 0.3, 0.5, 0.77, 0.99}) {
    EXPECT_NEAR(RegularizedIncompleteBeta(1, 1, x), x, 1e-12);
    EXPECT_NEAR(RegularizedIncompleteBeta(3.5, 1, x), std::pow(x, 3.5), 1e-12);
    EXPECT_NEAR(RegularizedIncompleteBeta(1, 2.5, x), 1 - std::pow(1 - x, 2.5), 1e-12);
  }
  EXPECT_NEAR(RegularizedIncompleteBeta(3, 3, 0.5), 0.5, 1e-12);
  // I_0.4(2, 3) = sum_{j=2..4} C(4, j) 0.4^j 0.6^(4-j) = 0.5248.
  EXPECT_NEAR(RegularizedIncompleteBeta(2, 3, 0.4), 0.5248, 1e-12);
  EXPECT_EQ(RegularizedIncompleteBeta(2, 3, 0), 0);
  EXPECT_EQ(RegularizedIncompleteBeta(2, 3, 1), 1);
}

TEST(StatsTest, StudentTCdfClosedForms) {
  for (double t : {-7.0, -1.3, 0.0, 0.4, 2.0, 12.5}) {
    // df = 1 is Cauchy; df = 2 has F(t) = 1/2 + t / (2 sqrt(2 + t^2)).
    EXPECT_NEAR(StudentTCdf(t, 1), 0.5 + std::atan(t) / M_PI, 1e-12) << t;
    EXPECT_NEAR(StudentTCdf(t, 2), 0.5 + t / (2 * std::sqrt(2 + t * t)), 1e-12) << t;
  }
}

TEST(StatsTest, StudentTCdfMatchesTextbookQuantiles) {
  // Critical values from the standard t table (one-sided upper quantiles).
  struct Row { double df, t, cdf; };
  for (const Row& r : {Row{5, 2.015048, 0.95}, Row{10, 2.228139, 0.975}, Row{20, 2.845340, 0.995},
                       Row{30, 2.042272, 0.975}, Row{3, 5.840909, 0.995}, Row{120, 1.657651, 0.95},
                       Row{8, 1.396815, 0.90}}) {
    EXPECT_NEAR(StudentTCdf(r.t, r.df), r.cdf, 1e-4) << "df=" << r.df;
    EXPECT_NEAR(StudentTCdf(-r.t, r.df), 1 - r.cdf, 1e-4) << "df=" << r.df;
  }
}

TEST(StatsTest, WelchMatchesRDocumentationExamples) {
  // R: t.test(1:10, y = c(7:20)) -> t = -5.4349, df = 21.982, p-value = 1.855e-05
  std::vector<double> x, y;
  for (int i = 1; i <= 10; ++i) x.push_back(i);
  for (int i = 7; i <= 20; ++i) y.push_back(i);
  auto r = WelchTTest(x, y);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_NEAR(r->t, -5.4349, 1e-4);
  EXPECT_NEAR(r->df, 21.982, 1e-3);
  EXPECT_NEAR(r->p, 1.855e-05, 1e-8);
  // R: t.test(1:10, y = c(7:20, 200)) -> t = -1.6329, df = 14.165, p-value = 0.1245
  y.push_back(200);
  r = WelchTTest(x, y);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_NEAR(r->t, -1.6329, 1e-4);
  EXPECT_NEAR(r->df, 14.165, 1e-3);
  EXPECT_NEAR(r->p, 0.1245, 1e-4);
}

TEST(StatsTest, WelchEdgeCases) {
  EXPECT_FALSE(WelchTTest({1.0}, {1.0, 2.0}).ok());
  auto same = WelchTTest({3, 3, 3}, {3, 3});
  ASSERT_TRUE(same.ok());
  EXPECT_EQ(same->t, 0);
  EXPECT_EQ(same->p, 1);
  auto apart = WelchTTest({4, 4, 4}, {3, 3});
  ASSERT_TRUE(apart.ok());
  EXPECT_TRUE(std::isinf(apart->t) && apart->t > 0);
  EXPECT_EQ(apart->p, 0);
}

TEST(StatsTest, BootstrapIsDeterministicAndBracketsTheMean) {
  const std::vector<double> v = {76.1, 77.3, 77.0, 78.2, 76.8};
  auto a = BootstrapMeanCi(v, kBootstrapSeed);
  auto b = BootstrapMeanCi(v, kBootstrapSeed);
  auto c = BootstrapMeanCi(v, kBootstrapSeed + 1);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_EQ(a->low, b->low);
  EXPECT_EQ(a->high, b->high);
  EXPECT_NE(a->low, c->low);
  EXPECT_LT(a->low, Mean(v));
  EXPECT_GT(a->high, Mean(v));
  EXPECT_GE(a->low, 76.1);
  EXPECT_LE(a->high, 78.2);
  auto one = BootstrapMeanCi({5.0}, kBootstrapSeed);
  ASSERT_TRUE(one.ok());
  EXPECT_EQ(one->low, 5.0);
  EXPECT_EQ(one->high, 5.0);
  EXPECT_FALSE(BootstrapMeanCi({}, kBootstrapSeed).ok());
}

TEST(StatsTest, BootstrapCiWidthMatchesNormalTheory) {
  // For n = 400 draws of N(0, 1) the 95% CI of the mean is about
  // +-1.96 / sqrt(400) = +-0.098 around the sample mean.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal(0, 1);
  std::vector<double> v(400);
  for (double& x : v) x = normal(rng);
  auto ci = BootstrapMeanCi(v, kBootstrapSeed);
  ASSERT_TRUE(ci.ok());
  const double half_width = (ci->high - ci->low) / 2;
  const double expected = 1.96 * SampleStd(v) / std::sqrt(400.0);
  EXPECT_NEAR(half_width, expected, 0.1 * expected);
  EXPECT_NEAR((ci->high + ci->low) / 2, Mean(v), 0.01);
}

TEST(StatsTest, BootstrapDiffCiCoversTheDifference) {
  const std::vector<double> a = {77.1, 76.5, 77.6, 77.0, 77.2};
  const std::vector<double> b = {71.0, 71.9, 71.3, 70.8, 71.6};
  auto ci = BootstrapMeanDiffCi(a, b, kBootstrapSeed);
  ASSERT_TRUE(ci.ok());
  const double diff = Mean(a) - Mean(b);
  EXPECT_LT(ci->low, diff);
  EXPECT_GT(ci->high, diff);
  // The difference of extremes bounds every resampled difference.
  EXPECT_GE(ci->low, 76.5 - 71.9);
  EXPECT_LE(ci->high, 77.6 - 70.8);
}

TEST(StatsTest, SummarizeCombinesEverything) {
  auto s = Summarize({1, 2, 3, 4, 5});
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->n, 5);
  EXPECT_DOUBLE_EQ(s->mean, 3);
  EXPECT_NEAR(s->std, std::sqrt(2.5), 1e-12);
  EXPECT_LT(s->ci.low, 3);
  EXPECT_GT(s->ci.high, 3);
}

// Expected values below: reports/testdata/independent_stats.py, which shares
// no code with stats.cc (t by Simpson integration of the density, bootstrap
// by its own mt19937_64 and by exact enumeration); hand checks where short.
const std::vector<double> kPairedA = {78.2, 75.9, 80.1, 77.4, 79.0};
const std::vector<double> kPairedB = {71.5, 72.8, 70.9, 73.0, 71.2};

TEST(StatsTest, PairedTTestMatchesIndependentValues) {
  // d = {6.7, 3.1, 9.2, 4.4, 7.8}: mean 31.2 / 5 = 6.24; squared deviations
  // sum to 24.652, sd = sqrt(24.652 / 4) = 2.48254, se = sd / sqrt(5) = 1.11023,
  // t = 6.24 / 1.11023 = 5.62048 on 4 df; two-sided p = 0.0049266.
  auto r = PairedTTest(kPairedA, kPairedB);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_NEAR(r->diff, 6.24, 1e-12);
  EXPECT_NEAR(r->se, 1.1102252024, 1e-9);
  EXPECT_NEAR(r->t, 5.6204813101, 1e-8);
  EXPECT_EQ(r->df, 4);
  EXPECT_NEAR(r->p, 0.0049265627, 1e-8);
  EXPECT_FALSE(PairedTTest({1, 2}, {1, 2, 3}).ok());
  EXPECT_FALSE(PairedTTest({1}, {2}).ok());
  auto constant = PairedTTest({3, 4, 5}, {2, 3, 4});  // every difference is 1
  ASSERT_TRUE(constant.ok());
  EXPECT_EQ(constant->se, 0);
  EXPECT_TRUE(std::isinf(constant->t) && constant->t > 0);
  EXPECT_EQ(constant->p, 0);
}

TEST(StatsTest, WelchAsTTestCarriesTheStandardError) {
  auto r = WelchAsTTest(kPairedA, kPairedB);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_NEAR(r->diff, 6.24, 1e-12);
  EXPECT_NEAR(r->se, 0.8311437902, 1e-9);
  EXPECT_NEAR(r->df, 6.5574786547, 1e-8);
  EXPECT_NEAR(r->p, 0.000188473176, 1e-9);
}

TEST(StatsTest, StudentTQuantileInvertsTheTable) {
  // The standard t table: t_{0.975,4} = 2.776445, t_{0.95,4} = 2.131847,
  // t_{0.80,4} = 0.940965; t_{0.975,7.5} = 2.333040 (Simpson, independent_stats.py).
  EXPECT_NEAR(StudentTQuantile(0.975, 4), 2.7764451052, 1e-8);
  EXPECT_NEAR(StudentTQuantile(0.95, 4), 2.1318467863, 1e-8);
  EXPECT_NEAR(StudentTQuantile(0.8, 4), 0.9409645772, 1e-8);
  EXPECT_NEAR(StudentTQuantile(0.025, 4), -2.7764451052, 1e-8);
  EXPECT_NEAR(StudentTQuantile(0.975, 7.5), 2.3330396269, 1e-7);
  EXPECT_EQ(StudentTQuantile(0.5, 3), 0);
  EXPECT_TRUE(std::isnan(StudentTQuantile(1, 3)));
}

TEST(StatsTest, BootstrapCiMatchesAnIndependentComputation) {
  const std::vector<double> d = {6.7, 3.1, 9.2, 4.4, 7.8};
  auto ci = BootstrapMeanCi(d, kBootstrapSeed);
  ASSERT_TRUE(ci.ok()) << ci.status();
  // The same recipe in Python from the published mt19937_64 definition:
  // [4.32, 8.14].
  EXPECT_NEAR(ci->low, 4.32, 1e-9);
  EXPECT_NEAR(ci->high, 8.14, 1e-9);
  // The exact bootstrap distribution (all 5^5 = 3125 resamples) has its 2.5%
  // and 97.5% points at 4.30 and 8.14; 10,000 Monte Carlo resamples land
  // within one grid step (0.02 here: a resample mean moves in steps of 0.1 / 5).
  EXPECT_NEAR(ci->low, 4.30, 0.021);
  EXPECT_NEAR(ci->high, 8.14, 0.021);
}

TEST(StatsTest, HolmMatchesAHandComputedExample) {
  // p = {0.01, 0.04, 0.03, 0.005, 0.20}, k = 5. Ascending: 0.005 x 5 = 0.025,
  // 0.01 x 4 = 0.04, 0.03 x 3 = 0.09, 0.04 x 2 = 0.08 -> running max 0.09,
  // 0.20 x 1 = 0.20.
  const std::vector<double> adjusted = HolmAdjust({0.01, 0.04, 0.03, 0.005, 0.20});
  const std::vector<double> expected = {0.04, 0.09, 0.09, 0.025, 0.20};
  ASSERT_EQ(adjusted.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) EXPECT_NEAR(adjusted[i], expected[i], 1e-15) << i;
  // Capped at 1; one p-value is its own adjustment.
  EXPECT_EQ(HolmAdjust({0.6, 0.7}), (std::vector<double>{1.0, 1.0}));
  EXPECT_EQ(HolmAdjust({0.03}), (std::vector<double>{0.03}));
  EXPECT_TRUE(HolmAdjust({}).empty());
}

// Values from R 4.2.2 (reports/testdata/independent_power.R): pt(t, df, ncp)
// and power.t.test(type = "paired", strict = TRUE), to 3 decimals and better.
TEST(StatsTest, NoncentralTCdfMatchesR) {
  const struct {
    double t, df, ncp, r;
  } cases[] = {{1.5, 4, 1, 0.640340865590031},    {2.776, 4, 2.5, 0.522649610723142},
               {-1, 2, 0.5, 0.103278571979702},   {0.3, 9, -1.2, 0.931651898286654},
               {3, 30, 2, 0.818487949987905},     {10, 5, 8, 0.663293106671708},
               {2, 4, 0, 0.941941738241592}};
  for (const auto& c : cases) {
    EXPECT_NEAR(NoncentralTCdf(c.t, c.df, c.ncp), c.r, 1e-9) << c.t << " " << c.df << " " << c.ncp;
  }
  // With ncp = 0 it is Student's t.
  EXPECT_NEAR(NoncentralTCdf(1.3, 7, 0), StudentTCdf(1.3, 7), 1e-12);
}

TEST(StatsTest, PowerSeedsAndDetectableEffectMatchR) {
  const struct {
    int n;
    double delta, sd, power;
  } cases[] = {{5, 5.7, 10, 0.16788369388689},  {5, 2.8, 3, 0.359676258398885},  {3, 5.7, 15, 0.0698522127036462},
               {10, 1, 1, 0.803096856633018},   {5, 8.3, 12, 0.223582752130974}, {20, 0.5, 1, 0.564504418439084}};
  for (const auto& c : cases) {
    EXPECT_NEAR(TTestPower(c.delta, c.sd / std::sqrt(c.n), c.n - 1), c.power, 1e-6) << c.n << " " << c.delta;
    EXPECT_NEAR(TTestPower(-c.delta, c.sd / std::sqrt(c.n), c.n - 1), c.power, 1e-6) << "two-sided";
  }
  // R's n (ceiling): 26.14 -> 27, 11.08 -> 12, 18.42 -> 19, 9.94 -> 10.
  EXPECT_EQ(SeedsForPower(5.7, 10), 27);
  EXPECT_EQ(SeedsForPower(2.8, 3), 12);
  EXPECT_EQ(SeedsForPower(8.3, 12), 19);
  EXPECT_EQ(SeedsForPower(1, 1), 10);
  // R solves for delta with uniroot(tol = eps^0.25 ~ 1.2e-4), so its delta
  // is that good; ours is bisected to 1e-12.
  EXPECT_NEAR(MinimalDetectableEffect(10 / std::sqrt(5.0), 4), 16.819981858219, 1e-4);
  EXPECT_NEAR(MinimalDetectableEffect(15 / std::sqrt(3.0), 2), 48.9606532553641, 1e-4);
  EXPECT_NEAR(MinimalDetectableEffect(1 / std::sqrt(10.0), 9), 0.996000679253344, 1e-4);
  EXPECT_NEAR(TTestPower(MinimalDetectableEffect(10 / std::sqrt(5.0), 4), 10 / std::sqrt(5.0), 4), 0.80, 1e-9);
}

// reports/testdata/independent_tost_power.R: R's integrate() of the same
// integral, and its seeded simulation of the test itself (2e6 draws, which
// agree with it within 0.0003).
TEST(StatsTest, TostPowerAndSeedsMatchR) {
  struct Case {
    double delta, margin, se, df, power;
  };
  for (const Case& c : {Case{0, 2, 0.787, 4, 0.420350035740465}, Case{0.5, 2, 0.5, 9, 0.866817703556805},
                        Case{0, 1, 0.4, 2.5, 0.335356669597641}, Case{0, 2, 1.5, 2, 0.0638814574871174},
                        Case{-1, 2, 0.3, 30, 0.946506623472698}}) {
    EXPECT_NEAR(TostPower(c.delta, c.margin, c.se, c.df), c.power, 1e-7) << c.delta << " " << c.se << " " << c.df;
    EXPECT_NEAR(TostPower(-c.delta, c.margin, c.se, c.df), c.power, 1e-7) << "symmetric in the true difference";
  }
  // Large df: s is se, and TOST is two z-tests at +-margin: Phi(m/se - z) - Phi(-m/se + z), z = 1.644854.
  const double z = 1.6448536269514722;
  const double by_hand = 0.5 * std::erfc(-(2.5 - z) / std::sqrt(2.0)) - 0.5 * std::erfc(-(-2.5 + z) / std::sqrt(2.0));
  EXPECT_NEAR(TostPower(0, 2.5, 1, 1e6), by_hand, 1e-5);
  // A margin the test cannot reach: the interval is wider than it on every draw but the rarest.
  EXPECT_LT(TostPower(0, 0.1, 10, 3), 1e-6);
  EXPECT_TRUE(std::isnan(TostPower(0, 0, 1, 4)));
  EXPECT_TRUE(std::isnan(TostPower(0, 2, 0, 4)));
  // R's uniroot to 1e-12 on its integrate(): the two integrals agree to about 1e-8.
  EXPECT_NEAR(NarrowestEquivalenceMargin(1, 4), 3.57873209138918, 1e-6);
  EXPECT_NEAR(NarrowestEquivalenceMargin(0.787, 4), 2.81646215592328, 1e-6);
  EXPECT_NEAR(NarrowestEquivalenceMargin(0.5, 9), 1.58856412159737, 1e-6);
  EXPECT_NEAR(TostPower(0, NarrowestEquivalenceMargin(1, 4), 1, 4), 0.80, 1e-9);
  EXPECT_EQ(SeedsForTostPower(2, 1.76), 9);
  EXPECT_EQ(SeedsForTostPower(1, 1), 11);
  EXPECT_EQ(SeedsForTostPower(2, 3), 21);
  EXPECT_EQ(SeedsForTostPower(2, 1.76, 0.80, 0.05, 1000, /*two_samples=*/true), 8);
  EXPECT_EQ(SeedsForTostPower(1, 1, 0.80, 0.05, 1000, true), 10);
  EXPECT_EQ(SeedsForTostPower(2, 3, 0.80, 0.05, 1000, true), 20);
}

}  // namespace
}  // namespace carnet::reports
