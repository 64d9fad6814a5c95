#include "data/splits.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/status_macros.h"
#include "data/permutation.h"
#include "nlohmann/json.hpp"

namespace carnet::data {

absl::StatusOr<LogSplits> SplitLogs(int num_logs, uint64_t seed, const SplitFractions& f) {
  if (f.train < 0 || f.val < 0 || f.test < 0 || std::abs(f.train + f.val + f.test - 1.0) > 1e-9) {
    return absl::InvalidArgumentError(absl::StrCat("split fractions train ", f.train, ", val ", f.val, ", test ", f.test,
                                                   " must be non-negative and sum to 1"));
  }
  if (num_logs < 0) return absl::InvalidArgumentError(absl::StrCat("num_logs ", num_logs, " < 0"));
  auto share = [&](double fraction) {
    int n = static_cast<int>(std::lround(fraction * num_logs));
    if (fraction > 0 && num_logs >= 3) n = std::max(n, 1);
    return n;
  };
  const int n_val = share(f.val), n_test = share(f.test);
  if (n_val + n_test > num_logs) {
    return absl::InvalidArgumentError(absl::StrCat(num_logs, " logs cannot give ", n_val, " val and ", n_test, " test logs"));
  }
  const std::vector<int64_t> order = SeededPermutation(num_logs, seed);
  LogSplits s;
  for (int i = 0; i < num_logs; ++i) {
    const int log = static_cast<int>(order[i]);
    if (i < n_val) s.val.push_back(log);
    else if (i < n_val + n_test) s.test.push_back(log);
    else s.train.push_back(log);
  }
  for (auto* v : {&s.train, &s.val, &s.test}) std::sort(v->begin(), v->end());
  return s;
}

absl::StatusOr<SplitSummary> SummarizeSplit(const Dataset& dataset, const std::string& name, const std::vector<int>& logs,
                                            const WindowSpec& spec, const ActionClassOptions& classes) {
  ASSIGN_OR_RETURN(const int throttle, dataset.SensorIndex("throttle"));
  ASSIGN_OR_RETURN(const int steer, dataset.SensorIndex("steer"));
  ASSIGN_OR_RETURN(const int brake, dataset.SensorIndex("brake"));
  SplitSummary out;
  out.name = name;
  out.num_logs = static_cast<int>(logs.size());
  std::vector<float> row(dataset.schema().sensors.size());
  for (int log : logs) {
    const int64_t n = dataset.log(log).num_steps;
    out.num_steps += n;
    const int64_t windows = WindowsInLog(n, spec);
    out.num_windows += windows;
    const int64_t label_offset = int64_t{spec.num_frames - 1} * spec.delta;
    for (int64_t p = 0; p < windows; ++p) {
      RETURN_IF_ERROR(dataset.ReadSensors(log, p + label_offset, row.data()));
      ++out.window_classes[ActionClass(row[throttle], row[steer], row[brake], classes)];
    }
  }
  return out;
}

std::string SplitSummariesToJson(const std::vector<SplitSummary>& summaries) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& s : summaries) {
    j[s.name] = {{"logs", s.num_logs},
                 {"steps", s.num_steps},
                 {"windows", s.num_windows},
                 {"window_action_classes", s.window_classes}};
  }
  return j.dump();
}

}  // namespace carnet::data
