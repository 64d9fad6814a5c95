// The claims section of a README: every claim test of one page (an
// experiment, or a tree of experiment outputs) in one table, with raw and
// Holm-adjusted p-values over that page's family of assessed tests, and,
// where one comparison was made in several experiments, each of them and a
// pooled estimate.
#ifndef CARNET_REPORTS_CLAIMS_SUMMARY_H_
#define CARNET_REPORTS_CLAIMS_SUMMARY_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "reports/table_writer.h"

namespace carnet::reports {

struct SummaryEntry {
  std::string experiment, profile;
  std::string metric;  // the table's metric id (reports/run_dir.h ExtractMetric)
  ClaimResult result;
};

// Entries test one comparison when claim, part, a, b, metric and profile are
// the same; pooled over experiments, the per-seed differences (all paired) or
// the values of each side (otherwise) are taken together and tested like one
// experiment's. `scope` names the page in the text, e.g. "this experiment".
absl::StatusOr<std::string> ClaimsSummaryMarkdown(const std::vector<SummaryEntry>& entries, const std::string& scope,
                                                  uint64_t bootstrap_seed = kBootstrapSeed, double alpha = 0.05);

}  // namespace carnet::reports

#endif  // CARNET_REPORTS_CLAIMS_SUMMARY_H_
