#include "reports/stats.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "absl/strings/str_cat.h"
#include "core/seeding.h"
#include "core/status_macros.h"

namespace carnet::reports {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

absl::Status CheckBootstrapArgs(const std::vector<double>& values, const char* what, int resamples,
                                double level) {
  if (values.empty()) return absl::InvalidArgumentError(absl::StrCat("bootstrap: ", what, " has no values"));
  if (resamples < 1) return absl::InvalidArgumentError(absl::StrCat("bootstrap: resamples = ", resamples));
  if (!(level > 0 && level < 1)) return absl::InvalidArgumentError(absl::StrCat("bootstrap: level = ", level));
  return absl::OkStatus();
}

// Mean of one resample of `values`. Indices come from rng() % n: the modulo
// bias is below n / 2^64, and unlike std::uniform_int_distribution the result
// is the same with every standard library.
double ResampleMean(const std::vector<double>& values, std::mt19937_64& rng) {
  const uint64_t n = values.size();
  double sum = 0;
  for (uint64_t i = 0; i < n; ++i) sum += values[rng() % n];
  return sum / static_cast<double>(n);
}

Interval PercentileInterval(std::vector<double> stats, double level) {
  std::sort(stats.begin(), stats.end());
  const double tail = (1 - level) / 2;
  return {Quantile(stats, tail), Quantile(stats, 1 - tail)};
}

// Continued fraction of I_x(a, b) (modified Lentz), converging fast for
// x < (a + 1) / (a + b + 2).
double BetaContinuedFraction(double a, double b, double x) {
  constexpr int kMaxIterations = 1000;
  constexpr double kEpsilon = 1e-15;
  constexpr double kTiny = 1e-300;
  const double qab = a + b, qap = a + 1, qam = a - 1;
  double c = 1;
  double d = 1 - qab * x / qap;
  if (std::fabs(d) < kTiny) d = kTiny;
  d = 1 / d;
  double h = d;
  for (int m = 1; m <= kMaxIterations; ++m) {
    const int m2 = 2 * m;
    double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
    d = 1 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1 / d;
    h *= d * c;
    aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
    d = 1 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1 / d;
    const double delta = d * c;
    h *= delta;
    if (std::fabs(delta - 1) < kEpsilon) break;
  }
  return h;
}

}  // namespace

double Mean(const std::vector<double>& values) {
  if (values.empty()) return kNaN;
  double sum = 0;
  for (double v : values) sum += v;
  return sum / static_cast<double>(values.size());
}

double SampleStd(const std::vector<double>& values) {
  if (values.size() < 2) return kNaN;
  const double mean = Mean(values);
  double ss = 0;
  for (double v : values) ss += (v - mean) * (v - mean);
  return std::sqrt(ss / static_cast<double>(values.size() - 1));
}

double Quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return kNaN;
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, sorted.size() - 1);
  const double frac = pos - static_cast<double>(lo);
  return sorted[lo] + frac * (sorted[hi] - sorted[lo]);
}

absl::StatusOr<Interval> BootstrapMeanCi(const std::vector<double>& values, uint64_t seed, int resamples,
                                         double level) {
  if (absl::Status s = CheckBootstrapArgs(values, "sample", resamples, level); !s.ok()) return s;
  std::mt19937_64 rng(DeriveSeed(seed, "bootstrap_mean"));
  std::vector<double> means(resamples);
  for (double& m : means) m = ResampleMean(values, rng);
  return PercentileInterval(std::move(means), level);
}

absl::StatusOr<Interval> BootstrapMeanDiffCi(const std::vector<double>& a, const std::vector<double>& b,
                                             uint64_t seed, int resamples, double level) {
  if (absl::Status s = CheckBootstrapArgs(a, "first sample", resamples, level); !s.ok()) return s;
  if (absl::Status s = CheckBootstrapArgs(b, "second sample", resamples, level); !s.ok()) return s;
  std::mt19937_64 rng(DeriveSeed(seed, "bootstrap_mean_diff"));
  std::vector<double> diffs(resamples);
  for (double& d : diffs) {
    const double mean_a = ResampleMean(a, rng);
    d = mean_a - ResampleMean(b, rng);
  }
  return PercentileInterval(std::move(diffs), level);
}

absl::StatusOr<Summary> Summarize(const std::vector<double>& values, uint64_t seed) {
  Summary s;
  s.n = static_cast<int>(values.size());
  s.mean = Mean(values);
  s.std = SampleStd(values);
  auto ci = BootstrapMeanCi(values, seed);
  if (!ci.ok()) return ci.status();
  s.ci = *ci;
  return s;
}

double RegularizedIncompleteBeta(double a, double b, double x) {
  if (!(a > 0 && b > 0) || !(x >= 0 && x <= 1)) return kNaN;
  if (x == 0 || x == 1) return x;
  // x^a (1-x)^b / (a B(a, b)), in logs to avoid overflow.
  const double log_front =
      std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x);
  if (x < (a + 1) / (a + b + 2)) return std::exp(log_front) * BetaContinuedFraction(a, b, x) / a;
  return 1 - std::exp(log_front) * BetaContinuedFraction(b, a, 1 - x) / b;
}

double StudentTCdf(double t, double df) {
  if (!(df > 0) || std::isnan(t)) return kNaN;
  if (std::isinf(t)) return t > 0 ? 1 : 0;
  // P(|T| > |t|) = I_{df / (df + t^2)}(df / 2, 1 / 2).
  const double tail = 0.5 * RegularizedIncompleteBeta(df / 2, 0.5, df / (df + t * t));
  return t > 0 ? 1 - tail : tail;
}

absl::StatusOr<WelchResult> WelchTTest(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() < 2 || b.size() < 2) {
    return absl::InvalidArgumentError(
        absl::StrCat("Welch t-test needs >= 2 values per group, got ", a.size(), " and ", b.size()));
  }
  const double na = a.size(), nb = b.size();
  const double va = std::pow(SampleStd(a), 2) / na, vb = std::pow(SampleStd(b), 2) / nb;
  const double diff = Mean(a) - Mean(b);
  WelchResult r;
  if (va + vb == 0) {
    r.df = na + nb - 2;
    if (diff == 0) return r;  // t = 0, p = 1
    r.t = diff > 0 ? std::numeric_limits<double>::infinity() : -std::numeric_limits<double>::infinity();
    r.p = 0;
    return r;
  }
  r.t = diff / std::sqrt(va + vb);
  r.df = (va + vb) * (va + vb) / (va * va / (na - 1) + vb * vb / (nb - 1));
  r.p = RegularizedIncompleteBeta(r.df / 2, 0.5, r.df / (r.df + r.t * r.t));
  return r;
}

absl::StatusOr<TTestResult> PairedTTest(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size() || a.size() < 2) {
    return absl::InvalidArgumentError(
        absl::StrCat("paired t-test needs two equal-length samples of >= 2 values, got ", a.size(), " and ", b.size()));
  }
  std::vector<double> d(a.size());
  for (size_t i = 0; i < a.size(); ++i) d[i] = a[i] - b[i];
  TTestResult r;
  r.diff = Mean(d);
  r.se = SampleStd(d) / std::sqrt(static_cast<double>(d.size()));
  r.df = static_cast<double>(d.size()) - 1;
  if (r.se == 0) {
    if (r.diff == 0) return r;  // t = 0, p = 1
    r.t = r.diff > 0 ? std::numeric_limits<double>::infinity() : -std::numeric_limits<double>::infinity();
    r.p = 0;
    return r;
  }
  r.t = r.diff / r.se;
  r.p = RegularizedIncompleteBeta(r.df / 2, 0.5, r.df / (r.df + r.t * r.t));
  return r;
}

absl::StatusOr<TTestResult> WelchAsTTest(const std::vector<double>& a, const std::vector<double>& b) {
  ASSIGN_OR_RETURN(WelchResult w, WelchTTest(a, b));
  TTestResult r;
  r.diff = Mean(a) - Mean(b);
  r.se = std::sqrt(std::pow(SampleStd(a), 2) / a.size() + std::pow(SampleStd(b), 2) / b.size());
  r.t = w.t;
  r.df = w.df;
  r.p = w.p;
  return r;
}

double StudentTQuantile(double q, double df) {
  if (!(q > 0 && q < 1) || !(df > 0)) return kNaN;
  if (q == 0.5) return 0;
  // The quantile's magnitude grows with 1 / df at small df; 1e6 covers q down to 1e-12 at df = 0.5.
  double lo = -1e6, hi = 1e6;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * std::max(1.0, std::fabs(lo)); ++i) {
    const double mid = (lo + hi) / 2;
    (StudentTCdf(mid, df) < q ? lo : hi) = mid;
  }
  return (lo + hi) / 2;
}

double ShiftedTCdf(double x, double se, double df) {
  if (se == 0) return x > 0 ? 1 : (x < 0 ? 0 : 0.5);
  return StudentTCdf(x / se, df);
}

double NoncentralTCdf(double t, double df, double delta) {
  if (!(df > 0) || std::isnan(t) || std::isnan(delta)) return kNaN;
  if (std::isinf(t)) return t > 0 ? 1 : 0;
  if (t < 0) return 1 - NoncentralTCdf(-t, df, -delta);  // T(delta) <= t  <=>  -T(delta) >= -t
  const double normal_tail = 0.5 * std::erfc(delta / std::sqrt(2.0));  // Phi(-delta)
  if (t == 0) return normal_tail;
  // AS 243 (Lenth 1989): sums over j of Poisson(delta^2 / 2) weights times
  // I_x(j + 1/2, df/2) and I_x(j + 1, df/2), x = t^2 / (t^2 + df).
  const double x = t * t / (t * t + df);
  const double lambda = delta * delta;
  double p = 0.5 * std::exp(-0.5 * lambda);
  double q = std::sqrt(2 / M_PI) * p * delta;
  double s = 0.5 - p;
  double a = 0.5;
  const double b = 0.5 * df;
  const double rxb = std::pow(1 - x, b);
  const double albeta = 0.5 * std::log(M_PI) + std::lgamma(b) - std::lgamma(0.5 + b);
  double xodd = RegularizedIncompleteBeta(a, b, x);
  double godd = 2 * rxb * std::exp(a * std::log(x) - albeta);
  double xeven = 1 - rxb;
  double geven = b * x * rxb;
  double tnc = p * xodd + q * xeven;
  for (int j = 1; j <= 10000 && 2 * s * (xodd - godd) > 1e-13; ++j) {
    a += 1;
    xodd -= godd;
    xeven -= geven;
    godd *= x * (a + b - 1) / a;
    geven *= x * (a + b - 0.5) / (a + 0.5);
    p *= lambda / (2 * j);
    q *= lambda / (2 * j + 1);
    s -= p;
    tnc += p * xodd + q * xeven;
  }
  return std::min(1.0, std::max(0.0, tnc + normal_tail));
}

double TTestPower(double effect, double se, double df, double alpha) {
  if (!(se > 0) || !(df > 0)) return kNaN;
  const double critical = StudentTQuantile(1 - alpha / 2, df);
  const double ncp = effect / se;
  return 1 - NoncentralTCdf(critical, df, ncp) + NoncentralTCdf(-critical, df, ncp);
}

double MinimalDetectableEffect(double se, double df, double power, double alpha) {
  if (!(se > 0) || !(df > 0)) return kNaN;
  double lo = 0, hi = se;
  while (TTestPower(hi, se, df, alpha) < power && hi < 1e12 * se) hi *= 2;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = (lo + hi) / 2;
    (TTestPower(mid, se, df, alpha) < power ? lo : hi) = mid;
  }
  return (lo + hi) / 2;
}

int SeedsForPower(double effect, double sd, double power, double alpha, int max_n, bool two_samples) {
  if (!(sd > 0)) return 2;
  for (int n = 2; n <= max_n; ++n) {
    const double df = two_samples ? 2.0 * (n - 1) : n - 1;
    if (TTestPower(effect, sd / std::sqrt(static_cast<double>(n)), df, alpha) >= power) return n;
  }
  return max_n + 1;
}

double TostPower(double true_diff, double margin, double se, double df, double alpha) {
  if (!(se > 0) || !(df > 0) || !(margin > 0)) return kNaN;
  const double t = StudentTQuantile(1 - alpha, df);
  auto phi = [](double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); };
  // u = s / se: V = df u^2 ~ chi^2_df, so f(u) = 2 df u f_chi2(df u^2). TOST
  // rejects both nulls only where margin - t s > 0, i.e. u < margin / (t se).
  const double half_df = df / 2;
  const double log_norm = std::log(2.0 * df) - half_df * std::log(2.0) - std::lgamma(half_df);
  auto density = [&](double u) {
    if (u <= 0) return df == 1 ? std::exp(log_norm) * std::sqrt(df) : 0.0;  // the limit u -> 0
    const double v = df * u * u;
    return std::exp(log_norm + std::log(u) + (half_df - 1) * std::log(v) - v / 2);
  };
  auto rejects = [&](double u) {
    const double half_width = margin - t * se * u;
    return half_width > 0 ? phi((half_width - true_diff) / se) - phi((-half_width - true_diff) / se) : 0.0;
  };
  // u keeps to 1 +- 10 / sqrt(df) but for a mass below 1e-20 (for df = 1, u = |Z|).
  const double spread = 10 / std::sqrt(df);
  const double lo = std::max(0.0, 1 - spread);
  const double hi = std::min(margin / (t * se), 1 + spread);
  if (!(hi > lo)) return 0;
  constexpr int kIntervals = 4000;  // even, for Simpson's rule
  const double h = (hi - lo) / kIntervals;
  double sum = rejects(lo) * density(lo) + rejects(hi) * density(hi);
  for (int i = 1; i < kIntervals; ++i) {
    const double u = lo + i * h;
    sum += (i % 2 == 1 ? 4 : 2) * rejects(u) * density(u);
  }
  return std::clamp(sum * h / 3, 0.0, 1.0);
}

double NarrowestEquivalenceMargin(double se, double df, double power, double alpha) {
  if (!(se > 0) || !(df > 0)) return kNaN;
  double lo = 0, hi = se;
  while (TostPower(0, hi, se, df, alpha) < power && hi < 1e12 * se) hi *= 2;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = (lo + hi) / 2;
    (TostPower(0, mid, se, df, alpha) < power ? lo : hi) = mid;
  }
  return (lo + hi) / 2;
}

int SeedsForTostPower(double margin, double sd, double power, double alpha, int max_n, bool two_samples) {
  if (!(sd > 0)) return 2;
  for (int n = 2; n <= max_n; ++n) {
    const double df = two_samples ? 2.0 * (n - 1) : n - 1;
    if (TostPower(0, margin, sd / std::sqrt(static_cast<double>(n)), df, alpha) >= power) return n;
  }
  return max_n + 1;
}

std::vector<double> HolmAdjust(const std::vector<double>& p) {
  const size_t k = p.size();
  std::vector<size_t> order(k);
  for (size_t i = 0; i < k; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t x, size_t y) { return p[x] < p[y]; });
  std::vector<double> adjusted(k);
  double running = 0;
  for (size_t rank = 0; rank < k; ++rank) {
    running = std::max(running, std::min(1.0, p[order[rank]] * static_cast<double>(k - rank)));
    adjusted[order[rank]] = running;
  }
  return adjusted;
}

}  // namespace carnet::reports
