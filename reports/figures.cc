#include "reports/figures.h"

#include <sys/wait.h>

#include <cmath>
#include <algorithm>
#include <cstdio>
#include <limits>
#include <map>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_replace.h"
#include "absl/strings/str_split.h"
#include "absl/strings/string_view.h"
#include "core/atomic_file.h"
#include "core/status_macros.h"
#include "reports/stats.h"

namespace carnet::reports {
namespace {

// A colour-blind-safe palette (Okabe-Ito), cycled.
constexpr const char* kColors[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000"};

std::string ShellQuote(const std::string& s) { return absl::StrCat("'", absl::StrReplaceAll(s, {{"'", "'\\''"}}), "'"); }

// A gnuplot double-quoted string.
std::string GpString(const std::string& s) {
  return absl::StrCat("\"", absl::StrReplaceAll(s, {{"\\", "\\\\"}, {"\"", "\\\""}}), "\"");
}

struct PngPaths {
  std::string dir, stem;  // <dir>/<stem>.png
};

absl::StatusOr<PngPaths> SplitPng(const std::string& png) {
  if (png.size() < 5 || png.substr(png.size() - 4) != ".png") {
    return absl::InvalidArgumentError(absl::StrCat("figure path must end in .png: ", png));
  }
  const size_t slash = png.rfind('/');
  PngPaths p;
  p.dir = slash == std::string::npos ? "." : png.substr(0, slash);
  p.stem = png.substr(slash == std::string::npos ? 0 : slash + 1);
  p.stem.resize(p.stem.size() - 4);
  return p;
}

std::string Preamble(const std::string& stem, const std::string& title, const GnuplotOptions& options) {
  return absl::StrCat("set terminal pngcairo size ", options.width, ",", options.height,
                      " noenhanced font 'DejaVu Sans,10'\n", "set output '", stem, ".png.tmp'\n",
                      "set title ", GpString(title), "\n", "set grid\n");
}

// Writes <stem>.gp and <stem>.dat, runs gnuplot in `dir`, publishes the PNG.
absl::Status RunGnuplot(const PngPaths& p, const std::string& script, const std::string& data,
                        const GnuplotOptions& options) {
  RETURN_IF_ERROR(CheckGnuplot(options));
  RETURN_IF_ERROR(MakeDirs(p.dir));
  const std::string base = absl::StrCat(p.dir, "/", p.stem);
  RETURN_IF_ERROR(WriteFileAtomically(base + ".dat", data));
  RETURN_IF_ERROR(WriteFileAtomically(base + ".gp", script));
  const std::string log = base + ".gnuplot.log";
  const std::string cmd = absl::StrCat("cd ", ShellQuote(p.dir), " && ", ShellQuote(options.gnuplot), " ",
                                       ShellQuote(p.stem + ".gp"), " > ", ShellQuote(p.stem + ".gnuplot.log"),
                                       " 2>&1");
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    auto text = ReadFile(log);
    return absl::InternalError(absl::StrCat("gnuplot failed on ", base, ".gp (exit ", WEXITSTATUS(rc),
                                            "): ", text.ok() ? *text : ""));
  }
  std::remove(log.c_str());
  if (std::rename((base + ".png.tmp").c_str(), (base + ".png").c_str()) != 0) {
    return absl::InternalError(absl::StrCat("gnuplot wrote no ", base, ".png.tmp"));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<CurveSeries> AggregateCurve(const std::string& name, const std::vector<std::vector<EpochRow>>& runs,
                                           const std::string& stage, const std::string& column) {
  std::map<int, std::vector<double>> by_epoch;
  for (const std::vector<EpochRow>& rows : runs) {
    for (const EpochRow& row : StageRows(rows, stage)) {
      ASSIGN_OR_RETURN(double v, RowValue(row, column));
      if (!std::isnan(v)) by_epoch[row.epoch].push_back(v);
    }
  }
  if (by_epoch.empty()) {
    return absl::NotFoundError(absl::StrCat("curve '", name, "': no run has values of '", column, "' in stage '",
                                            stage, "'"));
  }
  CurveSeries s;
  s.name = name;
  for (const auto& [epoch, values] : by_epoch) {
    const double mean = Mean(values);
    const double std = values.size() > 1 ? SampleStd(values) : 0.0;
    s.epoch.push_back(epoch);
    s.mean.push_back(mean);
    s.low.push_back(mean - std);
    s.high.push_back(mean + std);
    s.n.push_back(static_cast<int>(values.size()));
  }
  return s;
}

absl::Status CheckGnuplot(const GnuplotOptions& options) {
  const std::string cmd = absl::StrCat("command -v ", ShellQuote(options.gnuplot), " > /dev/null 2>&1");
  if (std::system(cmd.c_str()) != 0) {
    return absl::FailedPreconditionError(absl::StrCat(
        "figures need gnuplot ('", options.gnuplot,
        "' is not on PATH): install the Debian package gnuplot-nox (apt-get install gnuplot-nox, or run ci/setup)"));
  }
  return absl::OkStatus();
}

std::string CurveData(const CurvePlot& plot) {
  std::string data;
  for (size_t i = 0; i < plot.series.size(); ++i) {
    const CurveSeries& s = plot.series[i];
    if (i > 0) data += "\n\n";
    absl::StrAppend(&data, "# ", s.name, ": epoch mean low high n\n");
    for (size_t e = 0; e < s.epoch.size(); ++e) {
      absl::StrAppend(&data, absl::StrFormat("%g %.9g %.9g %.9g %d\n", s.epoch[e], s.mean[e], s.low[e], s.high[e],
                                             s.n[e]));
    }
  }
  return data;
}

absl::Status PlotCurves(const CurvePlot& plot, const std::string& png, const GnuplotOptions& options) {
  ASSIGN_OR_RETURN(PngPaths p, SplitPng(png));
  if (plot.series.empty()) return absl::InvalidArgumentError(absl::StrCat(png, ": a curve plot needs a series"));
  std::string script = Preamble(p.stem, plot.title, options);
  double last_epoch = 0;
  for (const CurveSeries& s : plot.series) {
    if (!s.epoch.empty()) last_epoch = std::max(last_epoch, s.epoch.back());
  }
  if (last_epoch <= 20) absl::StrAppend(&script, "set xtics 1\n");  // whole epochs, not 1.5
  if (plot.y_fit_from) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const CurveSeries& s : plot.series) {
      for (size_t e = 0; e < s.epoch.size(); ++e) {
        if (s.epoch[e] < *plot.y_fit_from) continue;
        for (double v : {s.low[e], s.high[e]}) {
          if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
        }
      }
    }
    if (lo <= hi && (!plot.log_y || lo > 0)) {
      const double pad = hi > lo ? 0.05 * (hi - lo) : std::max(0.05 * std::abs(hi), 1e-12);
      absl::StrAppend(&script, absl::StrFormat("set yrange [%.9g:%.9g]\n", plot.log_y ? lo : lo - pad, hi + pad));
    }
  }
  absl::StrAppend(&script, "set xlabel ", GpString(plot.x_label), "\nset ylabel ", GpString(plot.y_label),
                  "\nset key outside bottom center vertical\n", plot.log_y ? "set logscale y\n" : "", "plot \\\n");
  const std::string dat = GpString(p.stem + ".dat");
  std::vector<std::string> items;
  for (size_t i = 0; i < plot.series.size(); ++i) {
    const std::string color = kColors[i % std::size(kColors)];
    items.push_back(absl::StrCat(dat, " index ", i, " using 1:3:4 with filledcurves lc rgb '", color,
                                 "' fs transparent solid 0.2 noborder notitle"));
    items.push_back(absl::StrCat(dat, " index ", i, " using 1:2 with linespoints lc rgb '", color,
                                 "' lw 2 pt 7 ps 0.6 title ", GpString(plot.series[i].name)));
  }
  for (size_t i = 0; i < plot.levels.size(); ++i) {
    // Grey shades, dashed: references, not series.
    constexpr const char* kGreys[] = {"#404040", "#808080", "#a0a0a0"};
    items.push_back(absl::StrFormat("%.9g with lines dt %d lw 1.5 lc rgb '%s' title %s", plot.levels[i].value,
                                    static_cast<int>(2 + i % 3), kGreys[i % std::size(kGreys)],
                                    GpString(plot.levels[i].name)));
  }
  absl::StrAppend(&script, "  ", absl::StrJoin(items, ", \\\n  "), "\n");
  return RunGnuplot(p, script, CurveData(plot), options);
}

absl::Status PlotBars(const BarChart& chart, const std::string& png, const GnuplotOptions& options) {
  ASSIGN_OR_RETURN(PngPaths p, SplitPng(png));
  if (chart.groups.empty() || chart.values.size() != chart.groups.size()) {
    return absl::InvalidArgumentError(absl::StrCat(png, ": need one value list per group"));
  }
  std::string data = "# category";
  for (const std::string& g : chart.groups) absl::StrAppend(&data, " ", GpString(g));
  data += "\n";
  for (size_t c = 0; c < chart.categories.size(); ++c) {
    absl::StrAppend(&data, GpString(chart.categories[c]));
    for (size_t g = 0; g < chart.groups.size(); ++g) {
      if (chart.values[g].size() != chart.categories.size()) {
        return absl::InvalidArgumentError(absl::StrCat(png, ": group '", chart.groups[g], "' has ",
                                                       chart.values[g].size(), " values for ",
                                                       chart.categories.size(), " categories"));
      }
      absl::StrAppend(&data, absl::StrFormat(" %.9g", chart.values[g][c]));
    }
    data += "\n";
  }
  double top = 0;
  for (const std::vector<double>& g : chart.values) {
    for (double v : g) top = std::max(top, v);
  }
  std::string script = Preamble(p.stem, chart.title, options);
  absl::StrAppend(&script, "set ylabel ", GpString(chart.y_label),
                  "\nset style data histograms\nset style histogram clustered gap 1\n"
                  "set style fill solid 0.8 border -1\n",
                  absl::StrFormat("set yrange [0:%.9g]\n", top > 0 ? 1.1 * top : 1),
                  "set xtics rotate by -30 left\n"
                  "set key outside right top\nplot \\\n");
  const std::string dat = GpString(p.stem + ".dat");
  for (size_t g = 0; g < chart.groups.size(); ++g) {
    absl::StrAppend(&script, "  ", g == 0 ? dat : "''", " using ", g + 2, g == 0 ? ":xtic(1)" : "", " lc rgb '",
                    kColors[g % std::size(kColors)], "' title ", GpString(chart.groups[g]),
                    g + 1 < chart.groups.size() ? ", \\\n" : "\n");
  }
  return RunGnuplot(p, script, data, options);
}

std::string IntervalData(const IntervalPlot& plot) {
  auto clamp = [&](double v) { return std::clamp(v, plot.x_min, plot.x_max); };
  std::string data = "# row label estimate low high group\n";
  for (size_t i = 0; i < plot.rows.size(); ++i) {
    const IntervalRow& r = plot.rows[i];
    absl::StrAppend(&data, absl::StrFormat("%d %s %.9g %.9g %.9g %d\n", static_cast<int>(i + 1), GpString(r.label),
                                           clamp(r.estimate), clamp(r.low), clamp(r.high), r.group));
  }
  return data;
}

absl::Status PlotIntervals(const IntervalPlot& plot, const std::string& png, const GnuplotOptions& options) {
  ASSIGN_OR_RETURN(PngPaths p, SplitPng(png));
  if (plot.rows.empty()) return absl::InvalidArgumentError(absl::StrCat(png, ": a forest plot needs a row"));
  if (!(plot.x_min < plot.x_max)) return absl::InvalidArgumentError(absl::StrCat(png, ": empty x range"));
  if (!plot.colors.empty() && plot.colors.size() != plot.groups.size()) {
    return absl::InvalidArgumentError(absl::StrCat(png, ": ", plot.colors.size(), " colours for ", plot.groups.size(),
                                                   " groups"));
  }
  for (const IntervalRow& r : plot.rows) {
    if (r.group < 0 || r.group >= static_cast<int>(plot.groups.size())) {
      return absl::InvalidArgumentError(absl::StrCat(png, ": row '", r.label, "' has group ", r.group, " of ",
                                                     plot.groups.size()));
    }
  }
  GnuplotOptions sized = options;
  sized.height = std::max(options.height / 2, 160 + 28 * static_cast<int>(plot.rows.size()));
  std::string script = Preamble(p.stem, plot.title, sized);
  const int n = static_cast<int>(plot.rows.size());
  // Row 1 on top: y runs from n + 0.5 down to 0.5.
  absl::StrAppend(&script, "set xlabel ", GpString(plot.x_label), "\n",
                  absl::StrFormat("set xrange [%.9g:%.9g]\nset yrange [%d.5:0.5]\n", plot.x_min, plot.x_max, n),
                  "set ytics scale 0\nset grid noytics\nset key outside bottom center horizontal samplen 2\n",
                  plot.lines.empty() ? "" : "set tmargin 4\n");  // room for the lines' names under the title
  for (const ReferenceLevel& line : plot.lines) {
    absl::StrAppend(&script,
                    absl::StrFormat("set arrow from %.9g, graph 0 to %.9g, graph 1 nohead dt 2 lc rgb '#808080'\n",
                                    line.value, line.value),
                    absl::StrFormat("set label %s at %.9g, graph 1 offset 0, 0.7 center\n", GpString(line.name),
                                    line.value));
  }
  const std::string dat = GpString(p.stem + ".dat");
  std::vector<std::string> items;
  for (size_t g = 0; g < plot.groups.size(); ++g) {
    // One item per group (its key entry); rows of other groups are NaN there.
    items.push_back(absl::StrFormat("%s using ($6 == %d ? $3 : 1/0):1:4:5:ytic(2) with xerrorbars pt 7 ps 1.2 lw 2 "
                                    "lc rgb '%s' title %s",
                                    dat, static_cast<int>(g),
                                    plot.colors.empty() ? kColors[g % std::size(kColors)] : plot.colors[g],
                                    GpString(plot.groups[g])));
  }
  absl::StrAppend(&script, "plot \\\n  ", absl::StrJoin(items, ", \\\n  "), "\n");
  return RunGnuplot(p, script, IntervalData(plot), options);
}

absl::StatusOr<StripRow> LoadStripRow(const std::string& label, const std::vector<std::string>& pngs) {
  StripRow row{label, {}};
  for (const std::string& path : pngs) {
    cv::Mat m = cv::imread(path, cv::IMREAD_UNCHANGED);
    if (m.empty()) return absl::NotFoundError(absl::StrCat("image strip: cannot read ", path));
    if (m.channels() == 4) cv::cvtColor(m, m, cv::COLOR_BGRA2BGR);
    row.images.push_back(m);
  }
  return row;
}

}  // namespace carnet::reports
