// Reading a training run directory (CONTRACTS.md): result.json, metrics.csv
// and spec.json, and pulling one number out of it for a table.
#ifndef CARNET_REPORTS_RUN_DIR_H_
#define CARNET_REPORTS_RUN_DIR_H_

#include <map>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "nlohmann/json.hpp"

namespace carnet::reports {

// One row of metrics.csv: the fixed columns, then any extra ones by name.
struct EpochRow {
  std::string stage;
  int epoch = 0;
  double train_loss = 0;
  double val_loss = 0;
  double val_metric = 0;
  double lr = 0;
  double epoch_seconds = 0;
  std::map<std::string, double> extra;
};

absl::StatusOr<nlohmann::json> ReadJsonFile(const std::string& path);

// Parses metrics.csv; the header must start with the contract's columns.
// Empty cells and "nan" read as NaN.
absl::StatusOr<std::vector<EpochRow>> ParseMetricsCsv(const std::string& text, const std::string& what);
absl::StatusOr<std::vector<EpochRow>> ReadMetricsCsv(const std::string& path);

// True when <dir>/result.json exists and says "status": "finished".
bool RunFinished(const std::string& dir);

// A finished run, read whole.
struct RunRecord {
  std::string dir;
  nlohmann::json result;
  std::vector<EpochRow> metrics;  // empty when metrics.csv is absent
};
absl::StatusOr<RunRecord> LoadRun(const std::string& dir);

// One number of a run, named by `metric`:
//   "metrics.<key>"                 result.json "metrics" (e.g. metrics.val_accuracy)
//   "stages.<stage>.<a>.<b>"        a stage's entry of result.json (e.g. stages.joint.best.val_loss)
//   "gap:<stage>"                   val_loss - train_loss at the last epoch of <stage> in metrics.csv
//                                   (how much the stage overfits at the end)
//   "mean_gap:<stage>:<K>"          the mean of val_loss - train_loss over the last K epochs of <stage>
//                                   (all of them when it ran fewer): the over-fitting of a stage that
//                                   runs a fixed schedule, less noisy than one epoch's
// Errors name the run directory and the missing key.
absl::StatusOr<double> ExtractMetric(const RunRecord& run, const std::string& metric);

// One health check (train/health.h) a run's stage recorded in result.json
// "stages"[i]["health"].
struct RecordedHealthCheck {
  std::string stage, name, what;
  double value = 0, bound = 0;
  bool at_least = true, ok = true;
};
// Every check of every stage, in stage order (none when none were recorded).
std::vector<RecordedHealthCheck> HealthChecks(const nlohmann::json& result);

// The checks that failed as one line ("" when all passed or none were
// recorded), e.g. "vae kl_per_dim 0.0001 < 0.05; imitation
// accuracy_over_majority 0 < 1".
std::string FailedHealthChecks(const nlohmann::json& result);

// The rows of `stage`, in epoch order.
std::vector<EpochRow> StageRows(const std::vector<EpochRow>& rows, const std::string& stage);

// Column `column` of a row: one of the fixed names or an extra column,
// "1-<column>" for one minus it (e.g. 1-val_ms_ssim), or "<a>-<b>" for the
// difference of two columns (e.g. val_loss-train_loss, the over-fitting gap);
// "1-<a>-<b>" is 1 - (a - b).
absl::StatusOr<double> RowValue(const EpochRow& row, const std::string& column);

}  // namespace carnet::reports

#endif  // CARNET_REPORTS_RUN_DIR_H_
