// The first section of a tree's CLAIMS.md: one line per claim of
// published.json, in its order, saying where it was tested, our effect with
// its interval, and the verdict (reports/verdict.h's words), with links to
// the tables. The claims summary below it (reports/claims_summary.h) holds
// every test in full.
#ifndef CARNET_REPORTS_CLAIMS_INDEX_H_
#define CARNET_REPORTS_CLAIMS_INDEX_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "reports/claims_summary.h"

namespace carnet::reports {

// A claim answered outside the tables' tests, e.g. the parameter ratio
// (//tools:param_count's tables/params_claims.csv).
struct OutsideClaim {
  std::string claim;    // as in published.json
  std::string where;    // e.g. "params"
  std::string link;     // relative to the tree, e.g. "params/tables/params.md"
  std::string effect;   // e.g. "ratio 2.61 (paper 2.5)"
  std::string verdict;
};

// "## The paper's claims" and a table: # | claim | tested in | our effect |
// verdict. A claim tested in several tables shows each of its parts' first
// test and how many tests more the summary holds; an untested one says so.
std::string ClaimsIndexMarkdown(const std::vector<std::string>& claims, const std::vector<SummaryEntry>& entries,
                                const std::vector<OutsideClaim>& outside);

// The same claims, short, for a page outside the tree (the top README): #,
// claim, our effect and interval, the paper's effect, the power at it, the
// flagged runs, the verdict with links to the experiments' READMEs
// (`link_prefix` + "<experiment>/README.md", e.g. "reports/results/cpu/").
std::string ShortClaimsMarkdown(const std::vector<std::string>& claims, const std::vector<SummaryEntry>& entries,
                                const std::vector<OutsideClaim>& outside, const std::string& link_prefix);

// <dir>/tables/params_claims.csv as outside claims ("where" = `where`); none
// when the file does not exist.
absl::StatusOr<std::vector<OutsideClaim>> ReadParamClaims(const std::string& dir, const std::string& where);

}  // namespace carnet::reports

#endif  // CARNET_REPORTS_CLAIMS_INDEX_H_
