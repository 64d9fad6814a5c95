// The one verdict vocabulary for every paper claim a table checks, and the
// statistics each verdict rests on.
//
// Superiority claims ("A beats B", kind greater / less), on the 95% t interval
// of the difference (the interval that matches the t-test's p-value):
//   reproduced      the interval excludes 0 in the paper's direction
//   not reproduced  the interval includes 0; the line gives the smallest
//                   difference the test would detect with 80% power
//   contradicted    the interval excludes 0 in the opposite direction
// "No noticeable gain" claims (kind no_gain), as an equivalence test (two
// one-sided t-tests, TOST, at alpha) against a margin m written in the
// experiment spec: the 90% t interval of the difference, which is TOST's,
//   reproduced (equivalent within +-m)        lies inside (-m, +m)
//   inconclusive                              overlaps +-m
//   contradicted (a difference larger than m) lies wholly beyond +m or -m
// A difference is paired (mean, CIs and t of the per-seed differences) when
// both variants ran on exactly the same seeds, and so on the same per-seed
// data split; otherwise Welch's test of two independent samples.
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
  Interval bootstrap95;      // percentile bootstrap at 1 - alpha: of the paired differences, else a and b resampled apart
  double mde80 = std::numeric_limits<double>::quiet_NaN();  // (t_{1-alpha/2} + t_{0.80}) x se
};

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

// margin: the equivalence margin of a no_gain claim (> 0), unused otherwise.
Verdict Decide(ClaimKind kind, double margin, const Comparison& c);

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
