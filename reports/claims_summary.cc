#include "reports/claims_summary.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "core/status_macros.h"

namespace carnet::reports {
namespace {

using ComparisonKey = std::tuple<std::string, std::string, std::string, std::string, std::string, std::string>;

ComparisonKey KeyOf(const SummaryEntry& e) {
  const ClaimTest& t = e.result.test;
  return {t.claim, t.part, t.a, t.b, e.metric, e.profile};
}

std::string PCell(double p) {
  if (std::isnan(p)) return "-";
  return p < 1e-4 ? "< 0.0001" : absl::StrFormat("%.4f", p);
}

std::string What(const ClaimTest& t) { return t.part.empty() ? t.claim : absl::StrCat(t.part, " (part of \"", t.claim, "\")"); }

bool Assessed(const ClaimResult& r) { return r.verdict != Verdict::kNotAssessed && r.comparison.tested; }

// The entries of one comparison taken together as one sample.
absl::StatusOr<ClaimResult> Pool(const std::vector<const SummaryEntry*>& group, uint64_t seed, double alpha) {
  ClaimResult pooled = group.front()->result;
  bool all_paired = true;
  std::vector<double> a, b;
  for (const SummaryEntry* e : group) all_paired = all_paired && e->result.comparison.paired;
  // A run two experiments share (the same seed and stages, trained once by
  // the suite, train/stage_store.h) gives both the same values: it is one
  // observation, counted once (a pair of values when paired, else an
  // experiment's whole sample).
  std::set<std::pair<double, double>> pairs;
  std::set<std::pair<std::vector<double>, std::vector<double>>> samples;
  for (const SummaryEntry* e : group) {
    const Comparison& c = e->result.comparison;
    if (all_paired) {
      for (size_t i = 0; i < c.a.size() && i < c.b.size(); ++i) {
        if (!pairs.insert({c.a[i], c.b[i]}).second) continue;
        a.push_back(c.a[i]);
        b.push_back(c.b[i]);
      }
    } else if (samples.insert({c.a, c.b}).second) {
      a.insert(a.end(), c.a.begin(), c.a.end());
      b.insert(b.end(), c.b.begin(), c.b.end());
    }
  }
  if (all_paired) {
    ASSIGN_OR_RETURN(pooled.comparison, ComparePaired(a, b, seed, alpha));
  } else {
    ASSIGN_OR_RETURN(pooled.comparison, CompareUnpaired(a, b, seed, alpha));
  }
  const bool assessed = group.front()->result.verdict != Verdict::kNotAssessed;
  AssessClaim(pooled, assessed ? "" : group.front()->profile + " profile");
  return pooled;
}

}  // namespace

absl::StatusOr<std::string> ClaimsSummaryMarkdown(const std::vector<SummaryEntry>& entries, const std::string& scope,
                                                  uint64_t bootstrap_seed, double alpha) {
  if (entries.empty()) return std::string();
  // The family: every distinct assessed, tested comparison of the page,
  // once. Experiments that share runs (the suite trains a shared stage once)
  // report the same values for the same comparison: that is one test,
  // whichever experiments list it, not several.
  std::vector<double> family_p;
  std::vector<int> family_index(entries.size(), -1);
  std::map<std::pair<ComparisonKey, std::pair<std::vector<double>, std::vector<double>>>, int> distinct;
  for (size_t i = 0; i < entries.size(); ++i) {
    if (!Assessed(entries[i].result)) continue;
    const Comparison& c = entries[i].result.comparison;
    const auto [it, inserted] = distinct.insert({{KeyOf(entries[i]), {c.a, c.b}}, static_cast<int>(family_p.size())});
    if (inserted) family_p.push_back(entries[i].result.p);
    family_index[i] = it->second;
  }
  const std::vector<double> holm = HolmAdjust(family_p);

  std::string md = absl::StrCat("## Claims summary\n\n", entries.size(), " claim test", entries.size() == 1 ? "" : "s",
                                " in ", scope, ". ");
  if (family_p.empty()) {
    absl::StrAppend(&md, "None is assessed (see each line): the table lists the differences only.\n\n");
  } else {
    absl::StrAppend(&md, "Each verdict rests on its own test at alpha = ", alpha,
                    " (the 95% t interval for \"beats\" claims, TOST's 90% interval for \"no noticeable gain\" "
                    "claims); p is that test's: the two-sided t-test's, or for a \"no noticeable gain\" claim TOST's, "
                    "or where the estimate lies beyond the margin the one-sided test's of a difference beyond it. "
                    "Holm's adjustment is over the ",
                    family_p.size(), " distinct assessed test", family_p.size() == 1 ? "" : "s", " of ", scope,
                    " (the same runs listed by several experiments are one test), and a verdict that would not "
                    "survive it says so.\n\n");
  }
  absl::StrAppend(&md, "| Claim | Experiment / table | Difference | Test | p | Holm p | Verdict |\n"
                       "|:--|:--|--:|:--|--:|--:|:--|\n");
  for (size_t i = 0; i < entries.size(); ++i) {
    const SummaryEntry& e = entries[i];
    const ClaimResult& r = e.result;
    const Comparison& c = r.comparison;
    const std::string test =
        c.paired ? absl::StrCat("paired, ", c.a.size(), " seeds") : absl::StrCat("Welch, n = ", c.a.size(), " / ", c.b.size());
    const double adjusted = family_index[i] >= 0 ? holm[family_index[i]] : std::nan("");
    std::string verdict = r.label;
    if (family_index[i] >= 0 && VerdictRestsOnSignificance(r.verdict) && !(adjusted < alpha)) {
      absl::StrAppend(&verdict, " (not after Holm)");
    }
    absl::StrAppend(&md, "| ", What(r.test), " | ", e.experiment, " / ", r.table, " | ",
                    absl::StrFormat("%+.*f", r.decimals, c.test.diff), r.unit.empty() ? "" : " ", r.unit, " | ", test,
                    " | ", family_index[i] >= 0 ? PCell(r.p) : "-", " | ", PCell(adjusted), " | ", verdict, " |\n");
  }

  // One comparison in several experiments.
  std::map<ComparisonKey, std::vector<const SummaryEntry*>> groups;
  std::vector<ComparisonKey> order;
  for (const SummaryEntry& e : entries) {
    auto& g = groups[KeyOf(e)];
    if (g.empty()) order.push_back(KeyOf(e));
    g.push_back(&e);
  }
  bool heading = false;
  for (const ComparisonKey& key : order) {
    const std::vector<const SummaryEntry*>& group = groups[key];
    if (group.size() < 2) continue;
    if (!heading) {
      absl::StrAppend(&md, "\n### The same comparison in several experiments\n\n");
      heading = true;
    }
    std::vector<std::string> each;
    for (const SummaryEntry* e : group) {
      each.push_back(absl::StrCat(e->experiment, " (", e->result.label, ": ", ClaimEvidence(e->result), ")"));
    }
    const bool same_runs = std::all_of(group.begin(), group.end(), [&](const SummaryEntry* e) {
      return e->result.comparison.a == group.front()->result.comparison.a &&
             e->result.comparison.b == group.front()->result.comparison.b;
    });
    if (same_runs) {
      absl::StrAppend(&md, "- ", What(group.front()->result.test), " (metric `", group.front()->metric, "`, profile `",
                      group.front()->profile, "`) is listed by ", group.size(), " experiments (",
                      absl::StrJoin(group, ", ", [](std::string* out, const SummaryEntry* e) {
                        absl::StrAppend(out, e->experiment);
                      }),
                      ") on the same runs: one test, counted once in the Holm family, and nothing to pool.\n");
      continue;
    }
    ASSIGN_OR_RETURN(ClaimResult pooled, Pool(group, bootstrap_seed, alpha));
    absl::StrAppend(&md, "- ", What(group.front()->result.test), " (metric `", group.front()->metric, "`, profile `",
                    group.front()->profile, "`) is tested in ", group.size(), " experiments: ",
                    absl::StrJoin(each, "; "), ".\n  **Pooled, ", pooled.label, "**: ", ClaimEvidence(pooled),
                    ". The pooled estimate takes the runs of all ", group.size(),
                    " experiments together as one sample (",
                    pooled.comparison.paired ? "their per-seed differences" : "each model's values",
                    ", a run they share counted once); it is not in the Holm family, which already holds each "
                    "experiment's test.\n");
  }
  return md;
}

}  // namespace carnet::reports
