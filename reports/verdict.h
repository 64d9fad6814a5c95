// The one verdict vocabulary for every paper claim a table checks, and the
// statistics each verdict rests on.
//
// Superiority claims ("A beats B by about x", kind greater / less), on the
// 95% t interval of the difference (the interval of the t-test's p-value)
// and the paper's effect x (its published difference, or a relative one):
//   reproduced      the interval excludes 0 in the paper's direction
//   contradicted    the interval excludes 0 in the opposite direction
//   not reproduced  the interval includes 0 and excludes x: the data rule
//                   out an effect as large as the paper's
//   inconclusive    the interval includes both 0 and x (or the paper gives
//                   no x): the line gives the power at x and the seeds that
//                   80% power at x would need, from this run's variance
// Power and the minimal detectable effect come from the noncentral t
// (reports/stats.h TTestPower), not the normal shortcut.
// "No noticeable gain" claims (kind no_gain), as an equivalence test (two
// one-sided t-tests, TOST, at alpha) against a margin m written in the
// experiment spec: the 90% t interval of the difference, which is TOST's,
//   reproduced (equivalent within +-m)        lies inside (-m, +m)
//   inconclusive                              overlaps +-m
//   contradicted (a difference larger than m) lies wholly beyond +m or -m
// and the power beside it is TOST's to show equivalence if there is no true
// difference (exact, reports/stats.h TostPower).
// A difference is paired (mean, CIs and t of the per-seed differences) when
// both variants ran on exactly the same seeds; otherwise Welch's test of two
// independent samples. Bootstrap intervals exist only from kMinBootstrapRuns
// runs (pairs) on: below that, a percentile bootstrap of a handful of values
// is just their range.
#ifndef CARNET_REPORTS_VERDICT_H_
#define CARNET_REPORTS_VERDICT_H_

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "reports/stats.h"

namespace carnet::reports {

enum class ClaimKind {
  kGreater,  // the paper says mean(a) > mean(b)
  kLess,     // the paper says mean(a) < mean(b)
  kNoGain,   // the paper says a brings no noticeable gain over b: |mean(a) - mean(b)| < margin
};

absl::StatusOr<ClaimKind> ParseClaimKind(const std::string& name);  // "greater" | "less" | "no_gain"
std::string ClaimKindName(ClaimKind kind);

inline constexpr int kMinBootstrapRuns = 5;

struct SeededValue {
  uint64_t seed = 0;
  double value = 0;
};

// mean(a) - mean(b) and what is known about it.
struct Comparison {
  bool paired = false;       // per-seed differences (same seeds on both sides)
  std::vector<double> a, b;  // the values; aligned by seed when paired
  double alpha = 0.05;
  bool tested = false;       // a t-test exists: >= 2 pairs, or >= 2 values per side
  TTestResult test;          // paired t or Welch; test.diff is the difference in every case
  Interval ci95;             // t interval at 1 - alpha (the superiority verdicts')
  Interval ci90;             // t interval at 1 - 2 alpha (the equivalence test's)
  // Percentile bootstrap at 1 - alpha, of the per-seed differences when
  // paired (resampling seeds), else a and b resampled apart; only with at
  // least kMinBootstrapRuns runs (pairs) per side (has_bootstrap).
  bool has_bootstrap = false;
  Interval bootstrap95;
  double mde80 = std::numeric_limits<double>::quiet_NaN();  // exact: TTestPower(mde80, se, df) = 0.80
};

// What the data could decide about an effect x (the paper's): the power of
// this comparison's test at x and the seeds 80% power at x would need with
// this comparison's variance. NaN / 0 when untested or x is unknown.
struct PowerAt {
  double effect = std::numeric_limits<double>::quiet_NaN();
  double power = std::numeric_limits<double>::quiet_NaN();
  int seeds_for_80 = 0;
};
PowerAt PowerAtEffect(const Comparison& c, double effect);
// For a "no noticeable gain" claim, whose paper effect is none: the power of
// TOST to show equivalence within +-margin when there is no true difference
// (effect 0), and the seeds 80% power there would need (reports/stats.h
// TostPower). NaN / 0 when untested.
PowerAt PowerToShowEquivalence(const Comparison& c, double margin);

// a[i] and b[i] come from the same seed.
absl::StatusOr<Comparison> ComparePaired(const std::vector<double>& a, const std::vector<double>& b,
                                         uint64_t bootstrap_seed, double alpha = 0.05);
absl::StatusOr<Comparison> CompareUnpaired(const std::vector<double>& a, const std::vector<double>& b,
                                           uint64_t bootstrap_seed, double alpha = 0.05);
// Paired when a and b hold the same seeds (each once) and at least 2 of them,
// else unpaired.
absl::StatusOr<Comparison> CompareBySeed(const std::vector<SeededValue>& a, const std::vector<SeededValue>& b,
                                         uint64_t bootstrap_seed, double alpha = 0.05);

// The TOST p-value for margin m > 0: the larger of the one-sided p-values of
// H0 diff <= -m and H0 diff >= +m. 1 when untested.
double TostP(const Comparison& c, double margin);

enum class Verdict {
  kReproduced,
  kNotReproduced,
  kContradicted,
  kEquivalent,     // "reproduced (equivalent within +-m)"
  kInconclusive,
  kNotEquivalent,  // "contradicted (a difference larger than m)"
  kUntestable,     // fewer than 2 runs (pairs) per side
  kNotAssessed,    // the profile is too small to assess claims (smoke)
};

// margin: the equivalence margin of a no_gain claim (> 0), unused otherwise;
// paper_effect: the paper's a - b for a superiority claim (NaN: not given).
Verdict Decide(ClaimKind kind, double margin, const Comparison& c,
               double paper_effect = std::numeric_limits<double>::quiet_NaN());

// The printed verdict. `margin_text` is the margin as printed with its unit
// (e.g. "2.00 points"), used by the equivalence verdicts; `reason` by
// kNotAssessed (e.g. "smoke profile").
std::string VerdictLabel(Verdict verdict, const std::string& margin_text, const std::string& reason = "");

// The one-sided p-value of H0 |diff| <= m against a difference beyond the
// margin on the estimate's side (its 90% interval lies wholly beyond +-m
// exactly when this p < alpha). 1 when untested.
double BeyondMarginP(const Comparison& c, double margin);

// The p-value of the test a claim's verdict rests on, for a family-wise
// adjustment: the two-sided t-test's for superiority claims; for no_gain
// claims TOST's when the estimate lies within the margin, else
// BeyondMarginP; NaN when untested.
double ClaimP(ClaimKind kind, double margin, const Comparison& c);

// Whether the verdict says the data show something (reproduced,
// contradicted, equivalent, a difference beyond the margin), i.e. rests on
// a significant test whose p is ClaimP.
bool VerdictRestsOnSignificance(Verdict verdict);

}  // namespace carnet::reports

#endif  // CARNET_REPORTS_VERDICT_H_
