#include "reports/verdict.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "absl/strings/str_cat.h"
#include "core/status_macros.h"

namespace carnet::reports {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// diff +- t_q x se; [diff, diff] when se = 0.
Interval TInterval(const TTestResult& t, double q) {
  const double half = t.se == 0 ? 0 : StudentTQuantile(q, t.df) * t.se;
  return {t.diff - half, t.diff + half};
}

// The t-based parts, once `test` is known.
void FillTParts(Comparison& c) {
  c.ci95 = TInterval(c.test, 1 - c.alpha / 2);
  c.ci90 = TInterval(c.test, 1 - c.alpha);
  c.mde80 = MinimalDetectableEffect(c.test.se, c.test.df, 0.80, c.alpha);
}

}  // namespace

absl::StatusOr<ClaimKind> ParseClaimKind(const std::string& name) {
  if (name == "greater") return ClaimKind::kGreater;
  if (name == "less") return ClaimKind::kLess;
  if (name == "no_gain") return ClaimKind::kNoGain;
  return absl::InvalidArgumentError(absl::StrCat("claim test '", name, "' is not one of: greater, less, no_gain"));
}

std::string ClaimKindName(ClaimKind kind) {
  switch (kind) {
    case ClaimKind::kGreater: return "greater";
    case ClaimKind::kLess: return "less";
    case ClaimKind::kNoGain: return "no_gain";
  }
  return "";
}

absl::StatusOr<Comparison> ComparePaired(const std::vector<double>& a, const std::vector<double>& b,
                                         uint64_t bootstrap_seed, double alpha) {
  if (a.size() != b.size() || a.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("paired comparison needs two non-empty samples of one length, got ", a.size(), " and ", b.size()));
  }
  Comparison c;
  c.paired = true;
  c.a = a;
  c.b = b;
  c.alpha = alpha;
  std::vector<double> d(a.size());
  for (size_t i = 0; i < a.size(); ++i) d[i] = a[i] - b[i];
  c.has_bootstrap = static_cast<int>(d.size()) >= kMinBootstrapRuns;
  if (c.has_bootstrap) {
    ASSIGN_OR_RETURN(c.bootstrap95, BootstrapMeanCi(d, bootstrap_seed, kBootstrapResamples, 1 - alpha));
  }
  c.test.diff = Mean(d);
  c.tested = d.size() >= 2;
  if (c.tested) {
    ASSIGN_OR_RETURN(c.test, PairedTTest(a, b));
    FillTParts(c);
  }
  return c;
}

absl::StatusOr<Comparison> CompareUnpaired(const std::vector<double>& a, const std::vector<double>& b,
                                           uint64_t bootstrap_seed, double alpha) {
  Comparison c;
  c.a = a;
  c.b = b;
  c.alpha = alpha;
  c.has_bootstrap = static_cast<int>(std::min(a.size(), b.size())) >= kMinBootstrapRuns;
  if (c.has_bootstrap) {
    ASSIGN_OR_RETURN(c.bootstrap95, BootstrapMeanDiffCi(a, b, bootstrap_seed, kBootstrapResamples, 1 - alpha));
  }
  c.test.diff = Mean(a) - Mean(b);
  c.tested = a.size() >= 2 && b.size() >= 2;
  if (c.tested) {
    ASSIGN_OR_RETURN(c.test, WelchAsTTest(a, b));
    FillTParts(c);
  }
  return c;
}

absl::StatusOr<Comparison> CompareBySeed(const std::vector<SeededValue>& a, const std::vector<SeededValue>& b,
                                         uint64_t bootstrap_seed, double alpha) {
  std::map<uint64_t, double> by_seed_a, by_seed_b;
  for (const SeededValue& v : a) by_seed_a[v.seed] = v.value;
  for (const SeededValue& v : b) by_seed_b[v.seed] = v.value;
  bool same_seeds = by_seed_a.size() == a.size() && by_seed_b.size() == b.size() && a.size() >= 2 &&
                    by_seed_a.size() == by_seed_b.size();
  for (auto ia = by_seed_a.begin(), ib = by_seed_b.begin(); same_seeds && ia != by_seed_a.end(); ++ia, ++ib) {
    same_seeds = ia->first == ib->first;
  }
  std::vector<double> va, vb;
  if (same_seeds) {
    for (const auto& [seed, value] : by_seed_a) va.push_back(value);
    for (const auto& [seed, value] : by_seed_b) vb.push_back(value);
    return ComparePaired(va, vb, bootstrap_seed, alpha);
  }
  for (const SeededValue& v : a) va.push_back(v.value);
  for (const SeededValue& v : b) vb.push_back(v.value);
  return CompareUnpaired(va, vb, bootstrap_seed, alpha);
}

double TostP(const Comparison& c, double margin) {
  if (!c.tested) return 1;
  const double p_lower = 1 - ShiftedTCdf(c.test.diff + margin, c.test.se, c.test.df);  // H0: diff <= -m
  const double p_upper = ShiftedTCdf(c.test.diff - margin, c.test.se, c.test.df);      // H0: diff >= +m
  return std::max(p_lower, p_upper);
}

PowerAt PowerAtEffect(const Comparison& c, double effect) {
  PowerAt p;
  p.effect = effect;
  if (!c.tested || std::isnan(effect) || !(c.test.se > 0)) return p;
  p.power = TTestPower(effect, c.test.se, c.test.df, c.alpha);
  // The same spread at n seeds: se scales as 1 / sqrt(n).
  const double n_now = static_cast<double>(c.paired ? c.a.size() : std::min(c.a.size(), c.b.size()));
  p.seeds_for_80 = SeedsForPower(effect, c.test.se * std::sqrt(n_now), 0.80, c.alpha, 1000, !c.paired);
  return p;
}

PowerAt PowerToShowEquivalence(const Comparison& c, double margin) {
  PowerAt p;
  p.effect = 0;
  if (!c.tested || !(c.test.se > 0) || !(margin > 0)) return p;
  p.power = TostPower(0, margin, c.test.se, c.test.df, c.alpha);
  const double n_now = static_cast<double>(c.paired ? c.a.size() : std::min(c.a.size(), c.b.size()));
  p.seeds_for_80 = SeedsForTostPower(margin, c.test.se * std::sqrt(n_now), 0.80, c.alpha, 1000, !c.paired);
  return p;
}

Verdict Decide(ClaimKind kind, double margin, const Comparison& c, double paper_effect) {
  if (!c.tested) return Verdict::kUntestable;
  if (kind == ClaimKind::kNoGain) {
    if (c.ci90.low > -margin && c.ci90.high < margin) return Verdict::kEquivalent;
    if (c.ci90.low > margin || c.ci90.high < -margin) return Verdict::kNotEquivalent;
    return Verdict::kInconclusive;
  }
  const bool above = c.ci95.low > 0, below = c.ci95.high < 0;
  if (above || below) return above == (kind == ClaimKind::kGreater) ? Verdict::kReproduced : Verdict::kContradicted;
  // The interval holds 0: it rules out the paper's effect, or it cannot tell.
  const bool excludes_paper = !std::isnan(paper_effect) && (paper_effect < c.ci95.low || paper_effect > c.ci95.high);
  return excludes_paper ? Verdict::kNotReproduced : Verdict::kInconclusive;
}

std::string VerdictLabel(Verdict verdict, const std::string& margin_text, const std::string& reason) {
  switch (verdict) {
    case Verdict::kReproduced: return "reproduced";
    case Verdict::kNotReproduced: return "not reproduced";
    case Verdict::kContradicted: return "contradicted";
    case Verdict::kEquivalent: return absl::StrCat("reproduced (equivalent within ±", margin_text, ")");
    case Verdict::kInconclusive: return "inconclusive";
    case Verdict::kNotEquivalent: return absl::StrCat("contradicted (a difference larger than ", margin_text, ")");
    case Verdict::kUntestable: return "cannot be tested here";
    case Verdict::kNotAssessed: return absl::StrCat("not assessed (", reason, ")");
  }
  return "";
}

double BeyondMarginP(const Comparison& c, double margin) {
  if (!c.tested) return 1;
  if (c.test.diff >= 0) return 1 - ShiftedTCdf(c.test.diff - margin, c.test.se, c.test.df);
  return ShiftedTCdf(c.test.diff + margin, c.test.se, c.test.df);
}

double ClaimP(ClaimKind kind, double margin, const Comparison& c) {
  if (!c.tested) return kNaN;
  if (kind != ClaimKind::kNoGain) return c.test.p;
  return std::fabs(c.test.diff) <= margin ? TostP(c, margin) : BeyondMarginP(c, margin);
}

bool VerdictRestsOnSignificance(Verdict verdict) {
  return verdict == Verdict::kReproduced || verdict == Verdict::kContradicted || verdict == Verdict::kEquivalent ||
         verdict == Verdict::kNotEquivalent;
}

}  // namespace carnet::reports
