// Power planning (Colas, Sigaud and Oudeyer, "How Many Random Seeds?", 2018):
// from the claim tests of a finished run (a pilot, or the run itself), what
// each comparison could decide at the paper's effect and how many seeds
// would be needed. One table per page, in an experiment's README and in
// CLAIMS.md, so a reader sees before and after a long run what it can settle;
// `bazel run //reports:render -- --plan_power=DIR` prints it for a pilot.
#ifndef CARNET_REPORTS_POWER_PLAN_H_
#define CARNET_REPORTS_POWER_PLAN_H_

#include <string>
#include <vector>

#include "reports/claims_summary.h"

namespace carnet::reports {

// The seeds a planned run has: the MDE column is at this many.
inline constexpr int kPlannedSeeds = 5;

struct PowerPlanRow {
  const SummaryEntry* entry = nullptr;
  int n = 0;               // pairs (paired) or the smaller side's runs
  double sd = 0;           // SD of the per-seed differences (paired), else the pooled SD of one run
  double effect = 0;       // the paper's effect (NaN: none), or the margin of a no_gain claim
  double power_now = 0;    // at the paper's effect with n (NaN: no effect); no_gain: TOST's at none
  double mde_planned = 0;  // detectable with 80% power at kPlannedSeeds seeds (no_gain: the narrowest margin)
  int seeds_for_80 = 0;    // for 80% power there (0: no effect)
};

// One row per distinct tested superiority or equivalence comparison.
std::vector<PowerPlanRow> PowerPlan(const std::vector<SummaryEntry>& entries);

// "## Power at the paper's effect" with the rows above ("" when none).
std::string PowerPlanMarkdown(const std::vector<SummaryEntry>& entries);

}  // namespace carnet::reports

#endif  // CARNET_REPORTS_POWER_PLAN_H_
