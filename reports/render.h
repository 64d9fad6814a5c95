// Rebuilds every table and figure of an experiment output directory from its
// experiment.json and the run directories alone (no training): tables/,
// figures/ and README.md, the index a reader opens first. Same runs => same
// bytes (no timestamps, fixed bootstrap seed).
#ifndef CARNET_REPORTS_RENDER_H_
#define CARNET_REPORTS_RENDER_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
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
};

// Errors: no or malformed experiment.json, a table whose variant has no
// finished run, a finished run without the table's metric.
absl::StatusOr<RenderSummary> RenderExperiment(const std::string& out_dir, const Published& published,
                                               const GnuplotOptions& gnuplot = {});

}  // namespace carnet::reports

#endif  // CARNET_REPORTS_RENDER_H_
