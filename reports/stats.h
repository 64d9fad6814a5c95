// Summary statistics for repeated runs: mean, sample std, a percentile
// bootstrap CI of the mean with a fixed seed (so tables are reproducible),
// Welch's unequal-variance t-test and the paired t-test with an exact
// Student-t tail, Student-t quantiles and Holm's step-down adjustment.
#ifndef CARNET_REPORTS_STATS_H_
#define CARNET_REPORTS_STATS_H_

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"

namespace carnet::reports {

// The bootstrap seed every table uses unless told otherwise; fixed so that the
// same per-seed values always give the same intervals.
inline constexpr uint64_t kBootstrapSeed = 20221024;
inline constexpr int kBootstrapResamples = 10000;

struct Interval {
  double low = 0;
  double high = 0;
};

struct Summary {
  int n = 0;
  double mean = 0;
  double std = 0;  // sample std (n - 1); NaN when n < 2
  Interval ci;     // 95% percentile bootstrap CI of the mean
};

double Mean(const std::vector<double>& values);
// Sample standard deviation (divides by n - 1); NaN when n < 2.
double SampleStd(const std::vector<double>& values);

// Quantile q in [0,1] of sorted values, linearly interpolated (R's type 7).
double Quantile(const std::vector<double>& sorted, double q);

// Percentile bootstrap CI of the mean: `resamples` resamples of size n drawn
// with replacement from a stream derived from `seed`. n == 1 gives [x, x].
absl::StatusOr<Interval> BootstrapMeanCi(const std::vector<double>& values, uint64_t seed,
                                         int resamples = kBootstrapResamples, double level = 0.95);

// Percentile bootstrap CI of mean(a) - mean(b), a and b resampled
// independently (they are different runs, not pairs).
absl::StatusOr<Interval> BootstrapMeanDiffCi(const std::vector<double>& a, const std::vector<double>& b,
                                             uint64_t seed, int resamples = kBootstrapResamples,
                                             double level = 0.95);

absl::StatusOr<Summary> Summarize(const std::vector<double>& values, uint64_t seed = kBootstrapSeed);

// Regularized incomplete beta function I_x(a, b), a, b > 0, x in [0, 1].
double RegularizedIncompleteBeta(double a, double b, double x);

// P(T <= t) for Student's t with `df` > 0 degrees of freedom (df need not be
// an integer: Welch's df is not).
double StudentTCdf(double t, double df);

struct WelchResult {
  double t = 0;   // (mean(a) - mean(b)) / standard error
  double df = 0;  // Welch-Satterthwaite degrees of freedom
  double p = 1;   // two-sided p-value
};

// Welch's t-test of mean(a) == mean(b). Needs n >= 2 in each group. When both
// groups have zero variance, t is +-inf with p = 0 if the means differ, and
// t = 0 with p = 1 if they are equal (df is then n_a + n_b - 2).
absl::StatusOr<WelchResult> WelchTTest(const std::vector<double>& a, const std::vector<double>& b);

// The t statistic's parts of a difference of means: paired (mean of per-seed
// differences, sd / sqrt(n), df = n - 1) or Welch (difference of means,
// Welch standard error and Welch-Satterthwaite df).
struct TTestResult {
  double diff = 0;  // the estimated difference
  double se = 0;    // its standard error (0 when every value/difference is equal)
  double t = 0;     // diff / se (+-inf when se = 0 and diff != 0; 0 when both are 0)
  double df = 0;
  double p = 1;     // two-sided p-value
};

// Paired t-test of mean(a - b) == 0; a[i] and b[i] belong together (same
// seed). Needs a.size() == b.size() >= 2.
absl::StatusOr<TTestResult> PairedTTest(const std::vector<double>& a, const std::vector<double>& b);

// Welch's test in the same shape (diff = mean(a) - mean(b)).
absl::StatusOr<TTestResult> WelchAsTTest(const std::vector<double>& a, const std::vector<double>& b);

// The q-quantile of Student's t with df > 0, q in (0, 1) (bisection on
// StudentTCdf to 1e-12).
double StudentTQuantile(double q, double df);

// P(T <= x / se) for the t distribution with `df`, where se may be 0 (then
// 1 for x > 0, 0 for x < 0, 1/2 for x = 0).
double ShiftedTCdf(double x, double se, double df);

// P(T <= t) for the noncentral t with df > 0 and noncentrality delta
// (Lenth's algorithm AS 243: a Poisson-weighted series of incomplete beta
// functions, to 1e-12).
double NoncentralTCdf(double t, double df, double delta);

// The power of the two-sided t-test at level alpha of an effect `effect`
// whose estimate has standard error `se` and `df` degrees of freedom: the
// probability that |T| exceeds t_{1 - alpha/2, df} when T is noncentral t
// with noncentrality effect / se (both tails, R's power.t.test with
// strict = TRUE). NaN when se <= 0 or df <= 0.
double TTestPower(double effect, double se, double df, double alpha = 0.05);

// The smallest |effect| the test detects with `power` (by bisection on
// TTestPower): the exact minimal detectable effect.
double MinimalDetectableEffect(double se, double df, double power = 0.80, double alpha = 0.05);

// The smallest number of seeds n >= 2 at which a t-test reaches `power` at
// `effect` when its standard error is sd / sqrt(n): paired (per-seed
// differences with standard deviation `sd`, df = n - 1), or with
// `two_samples` two independent samples of n each (df = 2 (n - 1));
// `max_n` + 1 when even max_n does not.
int SeedsForPower(double effect, double sd, double power = 0.80, double alpha = 0.05, int max_n = 1000,
                  bool two_samples = false);

// The power of TOST (two one-sided t-tests at level alpha each, the 90%
// interval's test at alpha = 0.05) to show |diff| < margin when the true
// difference is `true_diff` and the estimate has standard error `se` with
// `df` degrees of freedom: P(|d| < margin - t s), t = t_{1 - alpha, df},
// with d ~ N(true_diff, se^2) and the estimated standard error s
// independent, s^2 / se^2 ~ chi^2_df / df (for Welch, Satterthwaite's
// approximation). Exact (Owen's Q as a one-dimensional integral over s,
// Simpson's rule), not the P1 + P2 - 1 shortcut, which goes negative for
// small n. NaN when se <= 0, df <= 0 or margin <= 0.
double TostPower(double true_diff, double margin, double se, double df, double alpha = 0.05);

// The narrowest margin TOST shows with `power` when there is no true
// difference (by bisection on TostPower): MinimalDetectableEffect's
// counterpart for an equivalence test. NaN when se <= 0 or df <= 0.
double NarrowestEquivalenceMargin(double se, double df, double power = 0.80, double alpha = 0.05);

// SeedsForPower's count for TOST: the smallest n >= 2 at which it reaches
// `power` to show equivalence within +-margin when there is no true
// difference and its standard error is sd / sqrt(n) (df = n - 1, or with
// `two_samples` 2 (n - 1)); max_n + 1 when even max_n does not.
int SeedsForTostPower(double margin, double sd, double power = 0.80, double alpha = 0.05, int max_n = 1000,
                      bool two_samples = false);

// Holm's step-down adjustment of a family of p-values, in the input's order:
// sort ascending, p_(i) * (k - i + 1) (1-based i), running maximum, capped at 1.
std::vector<double> HolmAdjust(const std::vector<double>& p);

}  // namespace carnet::reports

#endif  // CARNET_REPORTS_STATS_H_
