// experiment.json: what an experiment output directory holds, written by the
// runner (//experiments:*) before any training and read by //reports:render,
// which rebuilds every table and figure from it and the run directories.
//
//   {"experiment": "imitation_sim", "title": "...", "profile": "smoke",
//    "context": "one line on data and scale",
//    "variants": [{"id": "wm", "model": "World Models", "paper_model": "World Models"}],
//    "runs": [{"variant": "wm", "seed": 123, "dir": "runs/wm/s0-<hash>"}],
//    "tables": [TableSpec], "figures": [FigureSpec]}
//
// A run's "dir" (relative to the output directory) holds the runner's
// run_spec.json and train.log, and outcome.json {"run_dir": "<relative path of
// the training run directory>"} once the training engine has finished it.
//
// TableSpec: {"name", "title", "metric" (see reports/run_dir.h ExtractMetric),
//   "metric_label", "metric_note", "unit", "published_table"?, "decimals"?,
//   "note"? (a Markdown paragraph under the metric line),
//   "variants"? (subset, in order; default all), "claims"?: [{"claim", "part"?,
//   "test": "greater"|"less"|"no_gain", "a", "b", "relative"? (also state the
//   difference relative to b's mean, ours and the paper's), and for no_gain
//   "margin" (the equivalence margin, in the table's unit, > 0) and
//   "margin_why" (one line)}],
//   "reference_rows"?: "<file>" (reference rows after the variants': the
//   rows of <run_dir>/<file> of every finished run of the table's variants,
//   CONTRACTS.md "Reference rows"; a run without the file adds none)}
// FigureSpec, by "kind":
//   "curves": {"name", "title", "stage", "column" (reports/run_dir.h RowValue: a metrics.csv
//     column, "1-<column>" or "<a>-<b>", e.g. val_loss-train_loss), "y_label", "x_label"? (default "epoch",
//     the metrics.csv column on the x axis), "log_y"?, "y_fit_from"? (the y axis fits the points
//     from this x on: reports/figures.h CurvePlot), "variants"?,
//     "reference_rows"?: "<file>", "reference_metric"? (with it: a dashed level
//     per reference row, its mean of that metric)}
//     one line per variant: mean over seeds with a +-1 std band, from metrics.csv
//   "class_histogram": {"name", "title", "file"?} action classes per split from
//     the first finished run's <file> (default "splits.json", the shape of
//     data/splits.h SplitSummariesToJson)
//   "strips": {"name", "title", "samples", "max_images"?, "variants"?} one row per
//     variant: the sorted PNGs of <run_dir>/<samples>/ of its first finished run
#ifndef CARNET_REPORTS_EXPERIMENT_RECORD_H_
#define CARNET_REPORTS_EXPERIMENT_RECORD_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "nlohmann/json.hpp"
#include "reports/table_writer.h"

namespace carnet::reports {

inline constexpr char kExperimentRecordFile[] = "experiment.json";
inline constexpr char kOutcomeFile[] = "outcome.json";

struct VariantInfo {
  std::string id, model, paper_model;
};

struct PlannedRunRecord {
  std::string variant;
  uint64_t seed = 0;
  std::string dir;  // relative to the experiment output directory
};

struct TableSpec {
  TableInput layout;  // everything but rows (filled in from the runs)
  std::string metric;
  std::vector<std::string> variants;  // empty = all
  std::string reference_rows;         // "" = none
};

struct FigureSpec {
  std::string kind, name, title;
  std::string stage, column, y_label;  // curves
  std::string x_label = "epoch";       // curves
  bool log_y = false;
  std::string reference_rows, reference_metric;  // curves; "" = none
  std::optional<double> y_fit_from;    // curves: CurvePlot::y_fit_from
  std::string file = "splits.json";    // class_histogram
  std::string samples;                 // strips
  int max_images = 8;
  std::vector<std::string> variants;   // empty = all
};

struct ExperimentRecord {
  std::string experiment, title, profile, context;
  std::vector<VariantInfo> variants;
  std::vector<PlannedRunRecord> runs;
  std::vector<TableSpec> tables;
  std::vector<FigureSpec> figures;
};

// Parse table / figure specs (used for experiment specs too); `where` names
// the file and key path in errors.
absl::StatusOr<TableSpec> ParseTableSpec(const nlohmann::json& j, const std::string& where);
absl::StatusOr<FigureSpec> ParseFigureSpec(const nlohmann::json& j, const std::string& where);

absl::StatusOr<ExperimentRecord> ParseExperimentRecord(const nlohmann::json& j, const std::string& where);
absl::StatusOr<ExperimentRecord> LoadExperimentRecord(const std::string& out_dir);

// The directories below `root` that hold experiment.json, relative to it and
// sorted ("." when root is one); an experiment's own subdirectories are not
// searched.
std::vector<std::string> ExperimentDirsBelow(const std::string& root);

// The record as JSON; `tables` and `figures` are copied verbatim from the
// experiment spec so that the record reads like it.
nlohmann::json ExperimentRecordJson(const ExperimentRecord& record, const nlohmann::json& tables,
                                    const nlohmann::json& figures);

}  // namespace carnet::reports

#endif  // CARNET_REPORTS_EXPERIMENT_RECORD_H_
