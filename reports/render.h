// Rebuilds every table and figure of an experiment output directory from its
// experiment.json and the run directories alone (no training): tables/,
// figures/ and README.md, the index a reader opens first. Same runs => same
// bytes (no timestamps, fixed bootstrap seed).
#ifndef CARNET_REPORTS_RENDER_H_
#define CARNET_REPORTS_RENDER_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "reports/claims_index.h"
#include "reports/claims_summary.h"
#include "reports/figures.h"
#include "reports/published.h"

namespace carnet::reports {

struct RenderSummary {
  int runs_planned = 0;
  int runs_finished = 0;
  std::vector<std::string> tables;         // paths written, relative to the output directory
  std::vector<std::string> figures;        // likewise
  std::vector<std::string> skipped;        // figures without their inputs, with the reason
  std::vector<std::string> figure_errors;  // figures that failed (e.g. no gnuplot); tables are still written
  std::vector<SummaryEntry> claims;        // every claim test of every table
};

// A person's reading of an experiment's results, beside its README.md (which
// links it); the renderer never writes it.
inline constexpr char kReadingFile[] = "READING.md";

// The profile whose claims are not assessed: its runs are too small to say
// anything about the paper (they only show that the pipeline runs).
inline constexpr char kUnassessedProfile[] = "smoke";

// Errors: no or malformed experiment.json, a table whose variant has no
// finished run, a finished run without the table's metric.
// README.md holds the tables, a claims summary (reports/claims_summary.h)
// over this experiment's claim tests, the figures, and the builds that
// trained the runs (reports/provenance.h).
absl::StatusOr<RenderSummary> RenderExperiment(const std::string& out_dir, const Published& published,
                                               const GnuplotOptions& gnuplot = {});

struct TreeSummary {
  std::vector<std::string> experiments;  // output directories rendered, relative to the tree
  std::vector<RenderSummary> rendered;   // in the same order
  std::vector<std::string> waiting;      // not rendered: a variant has no finished run yet
  std::vector<OutsideClaim> outside;     // the claims answered outside the tables (params/)
  std::vector<std::string> figure_errors;  // CLAIMS.md's figure, when it failed (no gnuplot); the text is written
};

// Renders every experiment output directory below `tree_dir` (each directory
// holding experiment.json; run directories are not searched) and writes
// <tree_dir>/CLAIMS.md: the claims summary over all of them, with Holm over
// the whole tree and pooled estimates where one comparison was made in
// several experiments. An experiment in which some variant has no finished
// run yet (still training, e.g. in another batch of a suite) is not
// rendered: CLAIMS.md lists it as waiting, and its claims read untested.
absl::StatusOr<TreeSummary> RenderTree(const std::string& tree_dir, const Published& published,
                                       const GnuplotOptions& gnuplot = {});

}  // namespace carnet::reports

#endif  // CARNET_REPORTS_RENDER_H_
