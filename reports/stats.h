// Summary statistics for repeated runs: mean, sample std, a percentile
// bootstrap CI of the mean with a fixed seed (so tables are reproducible), and
// Welch's unequal-variance t-test with an exact Student-t tail.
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

}  // namespace carnet::reports

#endif  // CARNET_REPORTS_STATS_H_
