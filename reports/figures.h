// PNG figures: curves and bar charts through gnuplot (Debian gnuplot-nox);
// image strips are core/image_strip.h's. Each gnuplot figure keeps its script (.gp) and
// data (.dat) beside the PNG, so a figure can be restyled without the runs.
#ifndef CARNET_REPORTS_FIGURES_H_
#define CARNET_REPORTS_FIGURES_H_

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/image_strip.h"
#include "reports/run_dir.h"

namespace carnet::reports {

// One variant's curve: per epoch the mean over seeds and a band of +-1
// sample std (just the mean where only one seed reached that epoch).
struct CurveSeries {
  std::string name;
  std::vector<double> epoch, mean, low, high;
  std::vector<int> n;  // seeds that reached each epoch (early stopping differs)
};

// Aggregates column `column` of stage `stage` over the seeds' metrics.csv rows.
// NaN cells are skipped. NotFound when no seed has a row for `stage`.
absl::StatusOr<CurveSeries> AggregateCurve(const std::string& name,
                                           const std::vector<std::vector<EpochRow>>& runs,
                                           const std::string& stage, const std::string& column);

// A constant level drawn dashed across a curve plot (e.g. a reference
// driver's mean reward beside the agents' learning curves).
struct ReferenceLevel {
  std::string name;
  double value = 0;
};

struct CurvePlot {
  std::string title;
  std::string x_label = "epoch";
  std::string y_label;
  std::vector<CurveSeries> series;
  std::vector<ReferenceLevel> levels;
  bool log_y = false;
  // When set, the y axis fits the bands of the points at x >= y_fit_from
  // (earlier ones may leave the plot; all points when none is that far), so
  // a fast first fall does not flatten the rest of the curve.
  std::optional<double> y_fit_from;
};

struct BarChart {
  std::string title;
  std::string y_label;
  std::vector<std::string> categories;    // x axis, e.g. the 9 action classes
  std::vector<std::string> groups;        // one bar per group in each category, e.g. train/val/test
  std::vector<std::vector<double>> values;  // values[group][category]
};

// A forest plot: one row per item, the first at the top, its estimate and
// interval drawn horizontally, coloured by its group (e.g. a verdict), with
// dashed vertical reference lines (e.g. 0 and the paper's effect). Values
// beyond [x_min, x_max] are drawn at the frame's edge: a caller that lets one
// go there says so in the row's label.
struct IntervalRow {
  std::string label;
  double estimate = 0, low = 0, high = 0;
  int group = 0;  // index into IntervalPlot::groups
};

struct IntervalPlot {
  std::string title;
  std::string x_label;
  std::vector<std::string> groups;  // the key
  std::vector<std::string> colors;  // one per group ("#rrggbb"); empty: the palette's
  std::vector<IntervalRow> rows;
  std::vector<ReferenceLevel> lines;  // vertical, at x = value, named above the frame
  double x_min = -1, x_max = 1;
};

struct GnuplotOptions {
  std::string gnuplot = "gnuplot";  // the binary, found on PATH
  int width = 800, height = 500;
};

// FailedPrecondition naming the Debian package when gnuplot cannot be run.
absl::Status CheckGnuplot(const GnuplotOptions& options = {});

// Write <png> (and <stem>.gp, <stem>.dat beside it).
absl::Status PlotCurves(const CurvePlot& plot, const std::string& png, const GnuplotOptions& options = {});
absl::Status PlotBars(const BarChart& chart, const std::string& png, const GnuplotOptions& options = {});

// A forest plot's PNG (and .gp, .dat); its height grows with the rows.
absl::Status PlotIntervals(const IntervalPlot& plot, const std::string& png, const GnuplotOptions& options = {});

// Its data file: one line per row from the top (row index from 1, label,
// estimate, low, high, each clamped to the x range, and group).
std::string IntervalData(const IntervalPlot& plot);

// The gnuplot data file of a curve plot: one block per series (columns epoch,
// mean, low, high), blocks separated by two blank lines (gnuplot "index").
std::string CurveData(const CurvePlot& plot);

// Reads PNG files (e.g. a run's samples/) for a row of a figure strip
// (core/image_strip.h, LabelledStripStyle).
absl::StatusOr<StripRow> LoadStripRow(const std::string& label, const std::vector<std::string>& pngs);

}  // namespace carnet::reports

#endif  // CARNET_REPORTS_FIGURES_H_
