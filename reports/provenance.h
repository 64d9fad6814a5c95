// Which builds trained the runs of an experiment output directory: the
// "builds" of every run.json below <out>/runs (train/run_dir.h RunBuilds; a
// run.json from before build stamping counts as unstamped), and the checkout
// each run started in (its git_commit / git_dirty, which is not necessarily
// what was built). README.md lists them; publishing (reports/publish_results.sh)
// refuses an output whose runs do not all come from one clean stamped build.
#ifndef CARNET_REPORTS_PROVENANCE_H_
#define CARNET_REPORTS_PROVENANCE_H_

#include <map>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/build_stamp.h"

namespace carnet::reports {

struct RunProvenance {
  std::string run_json;             // relative to the output directory
  std::vector<BuildStamp> builds;   // in order of first use
  std::string checkout;             // "<commit>", "<commit> (dirty)" or "unknown"
};

struct Provenance {
  std::vector<RunProvenance> runs;  // sorted by path
  // Describe() of each build -> the number of run.json files naming it.
  std::map<std::string, int> builds;
  std::map<std::string, int> checkouts;
  // Every run from one build, stamped, with a known commit and a clean tree.
  bool SingleCleanBuild() const;
  // "## Provenance" section for README.md.
  std::string Markdown() const;
};

// Errors: a run.json that is not JSON or whose "builds" is malformed.
absl::StatusOr<Provenance> CollectProvenance(const std::string& out_dir);

}  // namespace carnet::reports

#endif  // CARNET_REPORTS_PROVENANCE_H_
