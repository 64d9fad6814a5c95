#include "reports/suite_time.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "core/atomic_file.h"
#include "core/status_macros.h"
#include "nlohmann/json.hpp"
#include "reports/experiment_record.h"
#include "reports/run_dir.h"

namespace carnet::reports {
namespace {

using nlohmann::json;

absl::StatusOr<double> Number(const json& object, const char* field, const std::string& where) {
  const auto it = object.find(field);
  if (it == object.end() || !it->is_number()) {
    return absl::DataLossError(absl::StrCat(where, ": '", field, "' is not a number"));
  }
  return it->get<double>();
}

// Calls `row(object, where)` for each line of the JSON-lines file `path`
// ("<path>: line <n>" as `where`); nothing when the file does not exist. A
// line that is not a JSON object is an error naming it.
absl::Status ForEachJsonLine(const std::string& path,
                             const std::function<absl::Status(const json&, const std::string&)>& row) {
  if (!std::filesystem::exists(path)) return absl::OkStatus();
  ASSIGN_OR_RETURN(const std::string text, ReadFile(path));
  int line_number = 0;
  for (absl::string_view line : absl::StrSplit(text, '\n', absl::SkipEmpty())) {
    const std::string where = absl::StrCat(path, ": line ", ++line_number);
    const json j = json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (!j.is_object()) return absl::DataLossError(absl::StrCat(where, " is not a JSON object"));
    RETURN_IF_ERROR(row(j, where));
  }
  return absl::OkStatus();
}

// The metrics.jsonl rows of `stages` beside run.json `path`, added to
// `overhead` by stage name (rows without step_seconds, of older builds, are
// left out).
absl::Status AddEpochOverhead(const std::string& path, const std::set<std::string>& stages,
                              std::map<std::string, EpochOverhead>* overhead) {
  if (stages.empty()) return absl::OkStatus();
  std::set<std::string> seen;
  const std::string metrics = absl::StrCat(path.substr(0, path.rfind('/') + 1), "metrics.jsonl");
  return ForEachJsonLine(metrics, [&](const json& row, const std::string& where) -> absl::Status {
    const std::string stage = row.value("stage", std::string());
    if (stages.count(stage) == 0 || !row.contains("step_seconds")) return absl::OkStatus();
    ASSIGN_OR_RETURN(const double epoch, Number(row, "epoch", where));
    ASSIGN_OR_RETURN(const double seconds, Number(row, "epoch_seconds", where));
    ASSIGN_OR_RETURN(const double steps, Number(row, "step_seconds", where));
    ASSIGN_OR_RETURN(const double eval, Number(row, "eval_seconds", where));
    EpochOverhead& o = (*overhead)[stage];
    o.stage = stage;
    if (seen.insert(stage).second) ++o.stages;
    ++o.epochs;
    o.epoch_seconds += seconds;
    o.work_seconds += steps + eval;
    if (epoch > 1) {
      o.later_epoch_seconds += seconds;
      o.later_work_seconds += steps + eval;
    }
    return absl::OkStatus();
  });
}

// The stages `run_json` (at `path`) trained itself, added to `time` and
// `overhead` (null: not read); a stage key already counted (`counted`) is
// not counted again.
absl::Status AddTrainedStages(const json& run_json, const std::string& path, std::set<std::string>* counted,
                              ExperimentTime* time, std::map<std::string, EpochOverhead>* overhead) {
  const auto times = run_json.find("stage_times");
  if (times == run_json.end()) return absl::OkStatus();  // a build older than stage_times
  if (!times->is_object()) return absl::DataLossError(absl::StrCat(path, ": 'stage_times' is not an object"));
  const json shared = run_json.value("shared_stages", json::object());
  std::set<std::string> trained_here;
  for (const auto& [stage, t] : times->items()) {
    const std::string where = absl::StrCat(path, ": stage_times.", stage);
    std::string key = absl::StrCat(path, "#", stage);  // not shared: its own
    if (shared.is_object() && shared.contains(stage) && shared[stage].is_object()) {
      if (!shared[stage].value("trained", false)) continue;  // reused from the store
      key = shared[stage].value("key", key);
    }
    if (!counted->insert(key).second) continue;
    if (!t.is_object()) return absl::DataLossError(absl::StrCat(where, " is not an object"));
    ASSIGN_OR_RETURN(const double epochs, Number(t, "epoch_seconds", where));
    ASSIGN_OR_RETURN(const double wall, Number(t, "last_sitting_wall_seconds", where));
    ASSIGN_OR_RETURN(const double cpu, Number(t, "last_sitting_cpu_seconds", where));
    ++time->stages_trained;
    time->stage_seconds += std::max(epochs, wall);
    time->stage_wall_seconds += wall;
    time->stage_cpu_seconds += cpu;
    if (t.contains("load_average_start") && t["load_average_start"].is_number()) {
      time->load_at_start.push_back(t["load_average_start"].get<double>());
    }
    trained_here.insert(stage);
  }
  return overhead == nullptr ? absl::OkStatus() : AddEpochOverhead(path, trained_here, overhead);
}

absl::StatusOr<SittingsTime> ReadSittings(const std::string& path) {
  SittingsTime s;
  RETURN_IF_ERROR(ForEachJsonLine(path, [&](const json& j, const std::string& where) -> absl::Status {
    ASSIGN_OR_RETURN(const double wall, Number(j, "wall_seconds", where));
    ASSIGN_OR_RETURN(const double job, Number(j, "job_seconds", where));
    ASSIGN_OR_RETURN(const double jobs, Number(j, "jobs", where));
    ++s.sittings;
    s.wall_seconds += wall;
    s.job_seconds += job;
    s.jobs = std::max(s.jobs, static_cast<int>(jobs));
    if (!j.value("ended", true)) ++s.killed;
    return absl::OkStatus();
  }));
  return s;
}

double Median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

std::string Row(const std::string& name, const ExperimentTime& t) {
  const double median_load = Median(t.load_at_start);
  return absl::StrFormat("| %s | %d | %d | %.2f | %d | %.2f | %s | %s |\n", name, t.runs, t.stages_trained,
                         t.stage_seconds / 3600, t.dqn_runs, t.dqn_seconds / 3600,
                         t.stage_wall_seconds > 0 ? absl::StrFormat("%.2f", t.stage_cpu_seconds / t.stage_wall_seconds)
                                                  : std::string("-"),
                         std::isnan(median_load) ? std::string("-") : absl::StrFormat("%.1f", median_load));
}

std::string Ratio(double a, double b) { return b > 0 ? absl::StrFormat("%.2f", a / b) : std::string("-"); }

std::string EpochOverheadMarkdown(const std::vector<EpochOverhead>& overhead) {
  if (overhead.empty()) return "";
  std::string md =
      "\n## Epoch time against its steps and validation\n\n"
      "Per stage, from the training runs' metrics.jsonl (each stage counted once): the epochs' wall time over the "
      "time of their training steps and validation passes (1.00: nothing else). A stage's first epoch also does its "
      "one-time set-up (a stage on frozen features encodes them there), so the last column leaves it out.\n\n"
      "| Stage | Stages | Epochs | Epoch / (steps + validation) | After the first epoch |\n"
      "|:--|--:|--:|--:|--:|\n";
  for (const EpochOverhead& o : overhead) {
    absl::StrAppend(&md, "| ", o.stage, " | ", o.stages, " | ", o.epochs, " | ", Ratio(o.epoch_seconds, o.work_seconds),
                    " | ", Ratio(o.later_epoch_seconds, o.later_work_seconds), " |\n");
  }
  return md;
}

// The finished run of planned directory `planned` below `out_dir`, added to
// `time` (its trained stages, a stage key in `counted` not again, and its DQN
// step) and `overhead` (null: not read); false when it has not finished.
absl::StatusOr<bool> AddFinishedRun(const std::string& out_dir, const std::string& planned,
                                    std::set<std::string>* counted, ExperimentTime* time,
                                    std::map<std::string, EpochOverhead>* overhead) {
  auto outcome = ReadJsonFile(absl::StrCat(out_dir, "/", planned, "/", kOutcomeFile));
  if (!outcome.ok() || !outcome->is_object() || !(*outcome)["run_dir"].is_string()) return false;
  const std::string run_dir = (*outcome)["run_dir"].get<std::string>();
  if (!RunFinished(absl::StrCat(out_dir, "/", run_dir))) return false;
  ++time->runs;
  // A DQN run's stages were trained by its backbone's training run.
  const std::string training = outcome->value("train_run_dir", run_dir);
  const std::string training_json = absl::StrCat(out_dir, "/", training, "/run.json");
  ASSIGN_OR_RETURN(const json trained, ReadJsonFile(training_json));
  RETURN_IF_ERROR(AddTrainedStages(trained, training_json, counted, time, overhead));
  if (training == run_dir) return true;
  const std::string dqn_json = absl::StrCat(out_dir, "/", run_dir, "/run.json");
  ASSIGN_OR_RETURN(const json dqn, ReadJsonFile(dqn_json));
  if (!dqn.contains("dqn_speed")) return true;  // a build older than dqn_speed
  ASSIGN_OR_RETURN(const double seconds, Number(dqn["dqn_speed"], "seconds", dqn_json + ": dqn_speed"));
  ASSIGN_OR_RETURN(const double cpu, Number(dqn["dqn_speed"], "cpu_seconds", dqn_json + ": dqn_speed"));
  ++time->dqn_runs;
  time->dqn_seconds += seconds;
  time->dqn_cpu_seconds += cpu;
  return true;
}

}  // namespace

absl::StatusOr<double> FinishedRunJobSeconds(const std::string& out_dir, const std::string& planned_dir) {
  std::set<std::string> counted;
  ExperimentTime time;
  // Its metrics rows are not read: the runner asks this of every finished run as it starts.
  ASSIGN_OR_RETURN(const bool finished, AddFinishedRun(out_dir, planned_dir, &counted, &time, /*overhead=*/nullptr));
  if (!finished) return absl::NotFoundError(absl::StrCat(out_dir, "/", planned_dir, ": not finished"));
  return time.stage_seconds + time.dqn_seconds;
}

absl::StatusOr<SuiteTime> ReadSuiteTime(const std::string& tree) {
  SuiteTime suite;
  std::set<std::string> counted;  // stage keys, across experiments: a shared stage counts once
  std::map<std::string, EpochOverhead> overhead;
  for (const std::string& rel : ExperimentDirsBelow(tree)) {
    const std::string out_dir = rel == "." ? tree : absl::StrCat(tree, "/", rel);
    ASSIGN_OR_RETURN(const ExperimentRecord record, LoadExperimentRecord(out_dir));
    ExperimentTime time;
    time.experiment = rel;
    for (const PlannedRunRecord& planned : record.runs) {
      RETURN_IF_ERROR(AddFinishedRun(out_dir, planned.dir, &counted, &time, &overhead).status());
    }
    suite.experiments.push_back(std::move(time));
  }
  for (auto& [stage, o] : overhead) suite.overhead.push_back(std::move(o));
  ASSIGN_OR_RETURN(suite.sittings, ReadSittings(tree + "/sittings.jsonl"));
  return suite;
}

std::string SuiteTimeMarkdown(const SuiteTime& time) {
  std::string md =
      "## Where the time went\n\n"
      "From the run records alone. A stage's job time is its epochs' seconds, or the wall time of its last "
      "sitting where that is longer (its setup and test pass); a stage several runs share counts once, in the "
      "experiment whose run trained it. CPU / wall is over each stage's last sitting, one thread each: 1.00 is a "
      "job that had a core to itself, less a machine shared with other work or a job paused (SIGSTOP, for a "
      "benchmark sitting). The load average as the stages started says how busy the machine was; the suite's own "
      "jobs make about their number of it.\n\n"
      "| Experiment | Runs | Stages trained | Stage job-hours | DQN runs | DQN job-hours | Stage CPU / wall | "
      "Load at stage starts (median) |\n"
      "|:--|--:|--:|--:|--:|--:|--:|--:|\n";
  ExperimentTime all;
  for (const ExperimentTime& t : time.experiments) {
    absl::StrAppend(&md, Row(t.experiment, t));
    all.runs += t.runs;
    all.stages_trained += t.stages_trained;
    all.stage_seconds += t.stage_seconds;
    all.stage_cpu_seconds += t.stage_cpu_seconds;
    all.stage_wall_seconds += t.stage_wall_seconds;
    all.load_at_start.insert(all.load_at_start.end(), t.load_at_start.begin(), t.load_at_start.end());
    all.dqn_runs += t.dqn_runs;
    all.dqn_seconds += t.dqn_seconds;
    all.dqn_cpu_seconds += t.dqn_cpu_seconds;
  }
  absl::StrAppend(&md, Row("all", all));
  absl::StrAppend(&md, absl::StrFormat("\n%.2f job-hours in all (stages %.2f, DQN %.2f).", (all.stage_seconds + all.dqn_seconds) / 3600,
                                       all.stage_seconds / 3600, all.dqn_seconds / 3600));
  const SittingsTime& s = time.sittings;
  if (s.sittings == 0) {
    absl::StrAppend(&md, " The runner recorded no sitting here (no sittings.jsonl).\n");
    return absl::StrCat(md, EpochOverheadMarkdown(time.overhead));
  }
  absl::StrAppend(
      &md, absl::StrFormat(" The runner recorded %d sitting%s (sittings.jsonl): %.2f h of wall time, %.2f job-hours on "
                           "%d slot%s, utilisation %.0f%%",
                           s.sittings, s.sittings == 1 ? "" : "s", s.wall_seconds / 3600, s.job_seconds / 3600, s.jobs,
                           s.jobs == 1 ? "" : "s",
                           s.wall_seconds > 0 ? 100 * s.job_seconds / (s.wall_seconds * s.jobs) : 0.0));
  if (s.killed > 0) {
    absl::StrAppend(&md, absl::StrFormat("; %d of them ended without a final record (killed outright), counted to "
                                         "their last minute's record",
                                         s.killed));
  }
  absl::StrAppend(&md, ".\n");
  return absl::StrCat(md, EpochOverheadMarkdown(time.overhead));
}

}  // namespace carnet::reports
