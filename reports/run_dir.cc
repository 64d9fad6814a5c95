#include "reports/run_dir.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "core/atomic_file.h"
#include "core/status_macros.h"
#include "train/metrics_columns.h"

namespace carnet::reports {
namespace {

using nlohmann::json;

using train::kMetricsColumns;
// EpochRow has one field per fixed column: a new column needs a field here.
static_assert(kMetricsColumns.size() == 7, "EpochRow has one field per fixed metrics.csv column");

absl::StatusOr<double> ParseCell(absl::string_view cell, const std::string& what, int line, const std::string& column) {
  if (cell.empty() || cell == "nan" || cell == "NaN") return std::numeric_limits<double>::quiet_NaN();
  double v;
  if (!absl::SimpleAtod(cell, &v)) {
    return absl::InvalidArgumentError(
        absl::StrCat(what, ":", line, ": column '", column, "': not a number: '", std::string(cell), "'"));
  }
  return v;
}

}  // namespace

absl::StatusOr<json> ReadJsonFile(const std::string& path) {
  ASSIGN_OR_RETURN(std::string text, ReadFile(path));
  json j = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return absl::DataLossError(absl::StrCat(path, ": not valid JSON"));
  return j;
}

absl::StatusOr<std::vector<EpochRow>> ParseMetricsCsv(const std::string& text, const std::string& what) {
  std::vector<std::string> lines = absl::StrSplit(text, '\n', absl::SkipWhitespace());
  if (lines.empty()) return absl::DataLossError(absl::StrCat(what, ": empty (no header)"));
  std::vector<std::string> header = absl::StrSplit(absl::StripSuffix(lines[0], "\r"), ',');
  for (size_t i = 0; i < kMetricsColumns.size(); ++i) {
    if (i >= header.size() || header[i] != kMetricsColumns[i]) {
      return absl::DataLossError(absl::StrCat(what, ": header column ", i + 1, " should be '", kMetricsColumns[i],
                                              "', got '", i < header.size() ? header[i] : "", "'"));
    }
  }
  std::vector<EpochRow> rows;
  for (size_t l = 1; l < lines.size(); ++l) {
    std::vector<std::string> cells = absl::StrSplit(absl::StripSuffix(lines[l], "\r"), ',');
    const int line = static_cast<int>(l) + 1;
    if (cells.size() != header.size()) {
      return absl::DataLossError(
          absl::StrCat(what, ":", line, ": ", cells.size(), " cells, header has ", header.size()));
    }
    EpochRow row;
    row.stage = cells[0];
    if (!absl::SimpleAtoi(cells[1], &row.epoch)) {
      return absl::DataLossError(absl::StrCat(what, ":", line, ": column 'epoch': not an integer: '", cells[1], "'"));
    }
    double* fixed[] = {&row.train_loss, &row.val_loss, &row.val_metric, &row.lr, &row.epoch_seconds};
    for (size_t c = 2; c < cells.size(); ++c) {
      ASSIGN_OR_RETURN(double v, ParseCell(cells[c], what, line, header[c]));
      if (c < kMetricsColumns.size()) {
        *fixed[c - 2] = v;
      } else {
        row.extra[header[c]] = v;
      }
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

absl::StatusOr<std::vector<EpochRow>> ReadMetricsCsv(const std::string& path) {
  ASSIGN_OR_RETURN(std::string text, ReadFile(path));
  return ParseMetricsCsv(text, path);
}

bool RunFinished(const std::string& dir) {
  auto result = ReadJsonFile(dir + "/result.json");
  return result.ok() && result->is_object() && result->value("status", "") == "finished";
}

absl::StatusOr<RunRecord> LoadRun(const std::string& dir) {
  RunRecord run;
  run.dir = dir;
  ASSIGN_OR_RETURN(run.result, ReadJsonFile(dir + "/result.json"));
  if (!run.result.is_object() || run.result.value("status", "") != "finished") {
    return absl::FailedPreconditionError(absl::StrCat(dir, "/result.json: status is not \"finished\""));
  }
  auto metrics = ReadMetricsCsv(dir + "/metrics.csv");
  if (metrics.ok()) {
    run.metrics = std::move(*metrics);
  } else if (!absl::IsNotFound(metrics.status())) {
    return metrics.status();
  }
  return run;
}

std::vector<RecordedHealthCheck> HealthChecks(const nlohmann::json& result) {
  std::vector<RecordedHealthCheck> checks;
  if (!result.contains("stages") || !result["stages"].is_array()) return checks;
  for (const nlohmann::json& stage : result["stages"]) {
    if (!stage.is_object() || !stage.contains("health") || !stage["health"].is_object()) continue;
    for (const auto& [name, check] : stage["health"].items()) {
      if (!check.is_object()) continue;
      checks.push_back({stage.value("name", "?"), name, check.value("what", ""), check.value("value", 0.0),
                        check.value("bound", 0.0), check.value("at_least", true), check.value("ok", true)});
    }
  }
  return checks;
}

std::string FailedHealthChecks(const nlohmann::json& result) {
  std::vector<std::string> failed;
  for (const RecordedHealthCheck& c : HealthChecks(result)) {
    if (c.ok) continue;
    failed.push_back(absl::StrFormat("%s %s %.4g %s %.4g", c.stage, c.name, c.value, c.at_least ? "<" : ">", c.bound));
  }
  return absl::StrJoin(failed, "; ");
}

std::vector<EpochRow> StageRows(const std::vector<EpochRow>& rows, const std::string& stage) {
  std::vector<EpochRow> out;
  for (const EpochRow& r : rows) {
    if (r.stage == stage) out.push_back(r);
  }
  std::stable_sort(out.begin(), out.end(), [](const EpochRow& a, const EpochRow& b) { return a.epoch < b.epoch; });
  return out;
}

absl::StatusOr<double> RowValue(const EpochRow& row, const std::string& column) {
  if (absl::StartsWith(column, "1-")) {
    ASSIGN_OR_RETURN(double v, RowValue(row, column.substr(2)));
    return 1 - v;
  }
  if (const size_t dash = column.find('-'); dash != std::string::npos) {
    const std::string a = column.substr(0, dash), b = column.substr(dash + 1);
    if (a.empty() || b.empty() || absl::StrContains(b, "-")) {
      return absl::InvalidArgumentError(
          absl::StrCat("column '", column, "': a difference is '<column>-<column>', e.g. val_loss-train_loss"));
    }
    ASSIGN_OR_RETURN(double va, RowValue(row, a));
    ASSIGN_OR_RETURN(double vb, RowValue(row, b));
    return va - vb;
  }
  if (column == "epoch") return row.epoch;
  if (column == "train_loss") return row.train_loss;
  if (column == "val_loss") return row.val_loss;
  if (column == "val_metric") return row.val_metric;
  if (column == "lr") return row.lr;
  if (column == "epoch_seconds") return row.epoch_seconds;
  auto it = row.extra.find(column);
  if (it == row.extra.end()) return absl::NotFoundError(absl::StrCat("metrics.csv has no column '", column, "'"));
  return it->second;
}

absl::StatusOr<double> ExtractMetric(const RunRecord& run, const std::string& metric) {
  absl::string_view m = metric;
  if (absl::ConsumePrefix(&m, "gap:")) {
    std::vector<EpochRow> rows = StageRows(run.metrics, std::string(m));
    if (rows.empty()) {
      return absl::NotFoundError(absl::StrCat(run.dir, "/metrics.csv: no rows for stage '", std::string(m), "'"));
    }
    return rows.back().val_loss - rows.back().train_loss;
  }
  if (absl::ConsumePrefix(&m, "mean_gap:")) {
    const size_t colon = m.rfind(':');
    int k = 0;
    if (colon == absl::string_view::npos || colon == 0 || !absl::SimpleAtoi(m.substr(colon + 1), &k) || k < 1) {
      return absl::InvalidArgumentError(
          absl::StrCat("metric '", metric, "': expected mean_gap:<stage>:<K> with K a positive integer"));
    }
    const std::string stage(m.substr(0, colon));
    std::vector<EpochRow> rows = StageRows(run.metrics, stage);
    if (rows.empty()) {
      return absl::NotFoundError(absl::StrCat(run.dir, "/metrics.csv: no rows for stage '", stage, "'"));
    }
    const size_t first = rows.size() > static_cast<size_t>(k) ? rows.size() - k : 0;
    double sum = 0;
    for (size_t i = first; i < rows.size(); ++i) sum += rows[i].val_loss - rows[i].train_loss;
    return sum / static_cast<double>(rows.size() - first);
  }
  std::vector<std::string> path = absl::StrSplit(metric, '.');
  const json* node = &run.result;
  std::string walked;
  for (size_t i = 0; i < path.size(); ++i) {
    const std::string& key = path[i];
    absl::StrAppend(&walked, walked.empty() ? "" : ".", key);
    if (i == 1 && path[0] == "stages") {
      // Stages are a list in result.json; address them by name.
      const json* found = nullptr;
      if (node->is_array()) {
        for (const json& s : *node) {
          if (s.is_object() && s.value("name", "") == key) found = &s;
        }
      }
      if (found == nullptr) {
        return absl::NotFoundError(absl::StrCat(run.dir, "/result.json: no stage named '", key, "'"));
      }
      node = found;
      continue;
    }
    if (!node->is_object() || !node->contains(key)) {
      return absl::NotFoundError(absl::StrCat(run.dir, "/result.json: no key '", walked, "'"));
    }
    node = &(*node)[key];
  }
  if (!node->is_number()) {
    return absl::InvalidArgumentError(absl::StrCat(run.dir, "/result.json: '", metric, "' is not a number"));
  }
  return node->get<double>();
}

}  // namespace carnet::reports
