#include "reports/power_plan.h"

#include <cmath>
#include <set>
#include <tuple>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "reports/stats.h"

namespace carnet::reports {
namespace {

std::string Num(double v, int decimals) { return std::isnan(v) ? "-" : absl::StrFormat("%.*f", decimals, v); }

}  // namespace

std::vector<PowerPlanRow> PowerPlan(const std::vector<SummaryEntry>& entries) {
  std::vector<PowerPlanRow> rows;
  std::set<std::tuple<std::string, std::string, std::string, std::vector<double>, std::vector<double>>> seen;
  for (const SummaryEntry& e : entries) {
    const ClaimResult& r = e.result;
    const Comparison& c = r.comparison;
    if (!c.tested) continue;
    if (!seen.insert({r.test.claim, r.test.part, e.metric, c.a, c.b}).second) continue;  // the same runs: one row
    PowerPlanRow row;
    row.entry = &e;
    row.n = static_cast<int>(c.paired ? c.a.size() : std::min(c.a.size(), c.b.size()));
    // The spread of one seed's difference: se x sqrt(n) (paired), and the
    // same scaling for two independent samples of n (se^2 = 2 s^2 / n).
    row.sd = c.test.se * std::sqrt(static_cast<double>(row.n)) / (c.paired ? 1.0 : std::sqrt(2.0));
    const double planned_se = c.test.se * std::sqrt(static_cast<double>(row.n) / kPlannedSeeds);
    const double planned_df = c.paired ? kPlannedSeeds - 1 : 2.0 * (kPlannedSeeds - 1);
    // What kPlannedSeeds could show: a difference, or for a no-gain claim a margin (at no true difference).
    row.mde_planned = r.test.kind == ClaimKind::kNoGain ? NarrowestEquivalenceMargin(planned_se, planned_df, 0.80, c.alpha)
                                                        : MinimalDetectableEffect(planned_se, planned_df, 0.80, c.alpha);
    // A no-gain claim's power is TOST's to show equivalence at no true difference (AssessClaim).
    row.effect = r.test.kind == ClaimKind::kNoGain ? r.test.margin : r.power.effect;
    row.power_now = r.power.power;
    row.seeds_for_80 = std::isnan(r.power.power) ? 0 : r.power.seeds_for_80;
    rows.push_back(row);
  }
  return rows;
}

std::string PowerPlanMarkdown(const std::vector<SummaryEntry>& entries) {
  const std::vector<PowerPlanRow> rows = PowerPlan(entries);
  if (rows.empty()) return "";
  std::string md = absl::StrCat(
      "## Power at the paper's effect\n\n"
      "What each comparison can decide, from its own spread (the noncentral t; reports/stats.h): the SD of one "
      "seed's difference, the power of the test at the paper's effect with the seeds there are, the difference ",
      kPlannedSeeds,
      " seeds detect with 80% power, and the seeds 80% power at the paper's effect would need. For a \"no "
      "noticeable gain\" claim the effect column is its equivalence margin, the power is that of its "
      "equivalence test (TOST) to show it were there no difference at all, and the detectable column the "
      "narrowest margin ", kPlannedSeeds, " seeds show with 80% power then.\n\n",
      "| Claim | Experiment / table | n | SD of a seed's difference | Paper's effect (margin) | Power now | "
      "Detectable at ",
      kPlannedSeeds, " seeds | Seeds for 80% power |\n|:--|:--|--:|--:|--:|--:|--:|--:|\n");
  for (const PowerPlanRow& row : rows) {
    const ClaimResult& r = row.entry->result;
    const int d = r.decimals;
    const std::string what = r.test.part.empty() ? r.test.claim : r.test.part;
    const bool equivalence = r.test.kind == ClaimKind::kNoGain;
    const std::string effect = std::isnan(row.effect) ? std::string("not given")
                               : equivalence           ? absl::StrFormat("±%.*f", d, row.effect)
                                                       : absl::StrFormat("%+.*f", d, row.effect);
    const std::string seeds = row.seeds_for_80 == 0 ? std::string("-")
                              : row.seeds_for_80 > 1000          ? std::string("> 1000")
                                                                 : absl::StrCat(row.seeds_for_80);
    absl::StrAppend(&md, "| ", what, " | ", row.entry->experiment, " / ", r.table, " | ", row.n, " | ", Num(row.sd, d),
                    " | ", effect, " | ", Num(row.power_now, 2), " | ", Num(row.mde_planned, d), " | ", seeds, " |\n");
  }
  return absl::StrCat(md, "\n");
}

}  // namespace carnet::reports
