#include "experiments/runner.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <thread>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "core/atomic_file.h"
#include "core/process_time.h"
#include "core/progress.h"
#include "core/status_macros.h"
#include "experiments/slurm_scripts.h"
#include "reports/experiment_record.h"
#include "reports/run_dir.h"
#include "reports/suite_time.h"

extern char** environ;

namespace carnet::experiments {
namespace {

namespace fs = std::filesystem;

bool Exists(const std::string& path) { return fs::exists(fs::path(path)); }

// Starts `argv` with stdout and stderr appended to `log`.
absl::StatusOr<pid_t> Spawn(const std::vector<std::string>& argv, const std::string& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return absl::InternalError(absl::StrCat("cannot start ", argv[0], ": ", strerror(rc)));
  return pid;
}

absl::Status WaitFor(pid_t pid, const std::string& what, const std::string& log) {
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) return absl::InternalError(absl::StrCat("waitpid failed for ", what));
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return absl::OkStatus();
  return absl::InternalError(absl::StrCat(what, " failed (",
                                          WIFEXITED(status) ? absl::StrCat("exit ", WEXITSTATUS(status))
                                                            : absl::StrCat("signal ", WTERMSIG(status)),
                                          "), see ", log));
}

std::string ArgValue(const Json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_array()) {
    std::vector<std::string> parts;
    for (const Json& e : v) parts.push_back(ArgValue(e));
    return absl::StrJoin(parts, ",");
  }
  return v.dump();
}

// The run directory //train:run printed last ("finished: DIR" or
// "already finished: DIR"), relative to `out_dir`.
absl::StatusOr<std::string> FinishedDirFromLog(const std::string& log, const std::string& out_dir) {
  ASSIGN_OR_RETURN(std::string text, ReadFile(log));
  std::string dir;
  for (absl::string_view line : absl::StrSplit(text, '\n')) {
    for (absl::string_view prefix : {"already finished: ", "finished: "}) {
      if (absl::StartsWith(line, prefix)) {
        dir = std::string(line.substr(prefix.size()));
        break;
      }
    }
  }
  if (dir.empty()) return absl::DataLossError(absl::StrCat(log, ": the engine printed no \"finished: DIR\" line"));
  const std::string rel = fs::relative(fs::path(dir), fs::path(out_dir)).string();
  if (rel.empty() || absl::StartsWith(rel, "..")) {
    return absl::DataLossError(absl::StrCat(log, ": run directory ", dir, " is outside ", out_dir));
  }
  return rel;
}

// The local scheduler's children, for the stop handler: SIGTERM, SIGINT or
// SIGHUP to the runner is passed on to every training and DQN step it
// started, which stop at their checkpoints (core/stop_signal.h), so that
// killing the runner leaves no orphans and the next start resumes them.
constexpr int kMaxLocalJobs = 64;
std::atomic<pid_t> local_children[kMaxLocalJobs];
std::atomic<bool> local_stop{false};

void StopLocalChildren(int) {
  local_stop.store(true);
  for (std::atomic<pid_t>& child : local_children) {
    const pid_t pid = child.load();
    if (pid > 0) kill(pid, SIGTERM);
  }
}

void WatchLocalChild(pid_t pid) {
  for (std::atomic<pid_t>& child : local_children) {
    pid_t empty = 0;
    if (child.compare_exchange_strong(empty, pid)) break;
  }
  if (local_stop.load()) kill(pid, SIGTERM);  // a signal between Spawn and here
}

void ForgetLocalChild(pid_t pid) {
  for (std::atomic<pid_t>& child : local_children) {
    pid_t expected = pid;
    if (child.compare_exchange_strong(expected, 0)) break;
  }
}

void StopChildrenOnSignals() {
  struct sigaction action = {};
  action.sa_handler = StopLocalChildren;
  action.sa_flags = SA_RESTART;  // wait() carries on and reaps them
  for (int signal : {SIGTERM, SIGINT, SIGHUP}) sigaction(signal, &action, nullptr);
}

std::string RunDir(const RunnerOptions& options, const PlannedRun& run) { return absl::StrCat(options.out_dir, "/", run.dir); }
std::string LogOf(const RunnerOptions& options, const PlannedRun& run) { return RunDir(options, run) + "/train.log"; }

// Writes the run spec and returns //train:run's command line for `run`.
absl::StatusOr<std::vector<std::string>> TrainCommand(const PlannedRun& run, const RunnerOptions& options) {
  const std::string dir = RunDir(options, run);
  RETURN_IF_ERROR(MakeDirs(dir));
  RETURN_IF_ERROR(WriteFileAtomically(dir + "/run_spec.json", run.document.dump(2) + "\n"));
  std::vector<std::string> argv = {options.train_binary, absl::StrCat("--spec=", dir, "/run_spec.json"),
                                   absl::StrCat("--out=", dir)};
  if (!options.stage_store.empty()) argv.push_back(absl::StrCat("--stage_store=", options.stage_store));
  return argv;
}

// Writes the DQN config and returns //rl:train_dqn's command line on the
// finished training run `train_dir` (relative to out_dir).
absl::StatusOr<std::vector<std::string>> DqnCommand(const PlannedRun& run, const std::string& train_dir,
                                                    const RunnerOptions& options) {
  const std::string dir = RunDir(options, run);
  RETURN_IF_ERROR(WriteFileAtomically(dir + "/dqn_config.json", run.dqn.at("config").dump(2) + "\n"));
  return std::vector<std::string>{options.dqn_binary, absl::StrCat("--run_dir=", options.out_dir, "/", train_dir),
                                  absl::StrCat("--stage=", run.dqn.at("stage").get<std::string>()),
                                  absl::StrCat("--config=", dir, "/dqn_config.json"), absl::StrCat("--out=", dir, "/dqn")};
}

absl::Status WriteOutcome(const PlannedRun& run, const std::string& train_dir, const RunnerOptions& options) {
  const Json outcome = run.dqn.is_null() ? Json{{"run_dir", train_dir}}
                                         : Json{{"run_dir", run.dir + "/dqn"}, {"train_run_dir", train_dir}};
  return WriteFileAtomically(absl::StrCat(RunDir(options, run), "/", reports::kOutcomeFile), outcome.dump() + "\n");
}

}  // namespace

const char* RunStateName(RunState state) {
  switch (state) {
    case RunState::kNew: return "new";
    case RunState::kInterrupted: return "interrupted";
    case RunState::kFinished: return "finished";
  }
  return "";
}

RunState StateOf(const std::string& out_dir, const PlannedRun& run) {
  const std::string dir = absl::StrCat(out_dir, "/", run.dir);
  auto outcome = reports::ReadJsonFile(absl::StrCat(dir, "/", reports::kOutcomeFile));
  if (outcome.ok() && outcome->is_object() && (*outcome)["run_dir"].is_string() &&
      reports::RunFinished(absl::StrCat(out_dir, "/", (*outcome)["run_dir"].get<std::string>()))) {
    return RunState::kFinished;
  }
  return Exists(dir + "/run_spec.json") ? RunState::kInterrupted : RunState::kNew;
}

std::vector<std::string> DatasetCommand(const std::string& binary, const DatasetPlan& dataset, const std::string& out) {
  std::vector<std::string> argv = {binary, absl::StrCat("--out=", out)};
  for (const auto& item : dataset.args.items()) argv.push_back(absl::StrCat("--", item.key(), "=", ArgValue(item.value())));
  return argv;
}

absl::Status BuildDatasets(const Plan& plan, const RunnerOptions& options) {
  for (const DatasetPlan& d : plan.datasets) RETURN_IF_ERROR(BuildDataset(d, options));
  return absl::OkStatus();
}

absl::Status BuildDataset(const DatasetPlan& d, const RunnerOptions& options) {
  const std::string manifest = d.dir + "/manifest.json";
  if (Exists(manifest)) return absl::OkStatus();
  if (d.external) {
    return absl::NotFoundError(absl::StrCat("--dataset ", d.dir, ": no manifest.json (not a carnet dataset)"));
  }
  auto tool = options.tools.find(d.tool);
  if (tool == options.tools.end() || tool->second.empty() || !Exists(tool->second)) {
    return absl::FailedPreconditionError(absl::StrCat(
        "dataset '", d.name, "' needs data tool '", d.tool, "'",
        d.tool == "simulator" ? " (//envs:record)" : " (//data:make_synthetic)", ", which this runner was not built with"));
  }
  const std::string building = d.dir + ".building";
  std::error_code ec;
  fs::remove_all(building, ec);  // what an interrupted build left
  RETURN_IF_ERROR(MakeDirs(fs::path(d.dir).parent_path().string()));
  RETURN_IF_ERROR(WriteFileAtomically(d.dir + ".recipe.json", Json{{"tool", d.tool}, {"args", d.args}}.dump(2)));
  const std::string log = d.dir + ".log";
  std::fprintf(stderr, "building dataset %s (%s) in %s\n", d.name.c_str(), d.tool.c_str(), d.dir.c_str());
  ASSIGN_OR_RETURN(pid_t pid, Spawn(DatasetCommand(tool->second, d, building), log));
  RETURN_IF_ERROR(WaitFor(pid, absl::StrCat("data tool ", d.tool, " for dataset '", d.name, "'"), log));
  if (!Exists(building + "/manifest.json")) {
    return absl::DataLossError(absl::StrCat("data tool ", d.tool, " wrote no ", building, "/manifest.json"));
  }
  fs::rename(building, d.dir, ec);
  if (ec) return absl::InternalError(absl::StrCat("cannot rename ", building, " to ", d.dir, ": ", ec.message()));
  return absl::OkStatus();
}

absl::Status WriteRecord(const Plan& plan, const std::string& out_dir) {
  RETURN_IF_ERROR(MakeDirs(out_dir));
  return WriteFileAtomically(absl::StrCat(out_dir, "/", reports::kExperimentRecordFile), plan.RecordJson().dump(2) + "\n");
}

namespace {

// Runs with a stage not introduced by an earlier run first, those sharing
// the most-used stages before the others; then the runs that only reuse
// (by the time they start, what they reuse is mostly trained).
std::vector<WorkItem> SharedStagesFirst(std::vector<WorkItem> items) {
  std::map<std::string, int> users;
  for (const WorkItem& w : items) {
    for (const std::string& id : w.run->stage_ids) ++users[id];
  }
  std::set<std::string> introduced;
  std::vector<std::pair<int, WorkItem>> trainers;
  std::vector<WorkItem> followers;
  for (WorkItem& w : items) {
    int most = 0;
    for (const std::string& id : w.run->stage_ids) {
      if (introduced.insert(id).second) most = std::max(most, users[id]);
    }
    if (most > 0) {
      trainers.emplace_back(most, std::move(w));
    } else {
      followers.push_back(std::move(w));
    }
  }
  std::stable_sort(trainers.begin(), trainers.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<WorkItem> ordered;
  for (auto& t : trainers) ordered.push_back(std::move(t.second));
  for (WorkItem& f : followers) ordered.push_back(std::move(f));
  return ordered;
}

}  // namespace

int DistinctStages(const std::vector<const Plan*>& plans) {
  std::set<std::string> ids;
  for (const Plan* plan : plans) {
    for (const PlannedRun& run : plan->runs) ids.insert(run.stage_ids.begin(), run.stage_ids.end());
  }
  return static_cast<int>(ids.size());
}

std::vector<std::string> StageLedger::TrainedTwice() const {
  std::vector<std::string> keys;
  for (const auto& [key, runs] : trained_by) {
    if (runs.size() > 1) keys.push_back(key);
  }
  return keys;
}

std::string StageLedger::Describe() const {
  int here = 0;
  for (const auto& [key, by] : trained_by) here += by.empty() ? 0 : 1;
  const std::vector<std::string> twice = TrainedTwice();
  return absl::StrCat(users.size(), " distinct stages: ", here, " trained by these runs, ",
                      users.size() - here, " taken from the store as earlier runs left it",
                      twice.empty() ? "; none trained twice" : absl::StrCat("; TRAINED TWICE: ", absl::StrJoin(twice, ", ")));
}

Json StageLedger::ToJson() const {
  Json j = Json::object();
  for (const auto& [key, n] : users) {
    auto it = trained_by.find(key);
    j[key] = Json{{"users", n}, {"trained_by", it == trained_by.end() ? Json::array() : Json(it->second)}};
  }
  return j;
}

absl::StatusOr<StageLedger> ReadStageLedger(const std::vector<WorkItem>& items) {
  StageLedger ledger;
  for (const WorkItem& w : items) {
    if (StateOf(w.out_dir, *w.run) != RunState::kFinished) continue;
    const std::string dir = absl::StrCat(w.out_dir, "/", w.run->dir);
    ASSIGN_OR_RETURN(Json outcome, reports::ReadJsonFile(absl::StrCat(dir, "/", reports::kOutcomeFile)));
    const std::string train_dir =
        absl::StrCat(w.out_dir, "/", outcome.value("train_run_dir", outcome.value("run_dir", std::string())));
    ASSIGN_OR_RETURN(Json record, reports::ReadJsonFile(train_dir + "/run.json"));
    if (!record.contains("shared_stages")) continue;
    for (const auto& item : record["shared_stages"].items()) {
      const std::string key = absl::StrCat(item.key(), ":", item.value().value("key", std::string()));
      ++ledger.users[key];
      auto& by = ledger.trained_by[key];
      if (item.value().value("trained", false)) by.push_back(train_dir);
    }
  }
  return ledger;
}

absl::StatusOr<ExecutionSummary> ExecuteRuns(const Plan& plan, const RunnerOptions& options) {
  RETURN_IF_ERROR(WriteRecord(plan, options.out_dir));
  std::vector<WorkItem> items;
  for (const PlannedRun& run : plan.runs) items.push_back({&run, options.out_dir});
  return ExecuteWork(std::move(items), options, absl::StrCat(plan.experiment, "/", plan.profile, " runs"));
}

namespace {

// The head of the last line of a run's log ("joint epoch 54/120 30/30 2.1
// batch/s"), "" while it has none.
std::string LastLogLine(const std::string& log) {
  std::ifstream in(log, std::ios::binary | std::ios::ate);
  if (!in) return "";
  const std::streamoff size = in.tellg();
  const std::streamoff from = std::max<std::streamoff>(0, size - 4096);
  std::string text(static_cast<size_t>(size - from), '\0');
  in.seekg(from);
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  absl::string_view line = absl::StripTrailingAsciiWhitespace(text);
  if (const size_t nl = line.rfind('\n'); nl != absl::string_view::npos) line.remove_prefix(nl + 1);
  line = line.substr(0, std::min(line.find(" | "), line.find(", ")));
  return std::string(line.substr(0, 60));
}

// waitpid() for any child, calling `meanwhile` about twice a second until one
// ends (-1: no child left).
pid_t WaitCallingMeanwhile(int* status, const std::function<void()>& meanwhile) {
  for (;;) {
    const pid_t pid = waitpid(-1, status, WNOHANG);
    if (pid != 0) return pid;
    meanwhile();
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
}

}  // namespace

std::string VariantOfKind(const std::string& kind) {
  const size_t bar = kind.rfind('|');
  return bar == std::string::npos ? kind : kind.substr(bar + 1);
}

double EstimateSecondsLeft(const std::vector<std::string>& pending,
                           const std::vector<std::pair<std::string, double>>& running,
                           const std::map<std::string, std::vector<double>>& finished, int jobs) {
  constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();
  if (jobs < 1) return kUnknown;
  // The fallbacks of a kind none of whose runs has finished: the mean by
  // variant across experiments (a variant costs about the same in every
  // experiment), else the mean of all runs. Both leave out runs that trained
  // nothing (every stage from the stage store: 0 s), which say nothing of
  // what a run that trains costs; the mean of all still mixes pipelines
  // with DQN.
  double all = 0;
  int n = 0;
  std::map<std::string, std::pair<double, int>> by_variant;
  for (const auto& [kind, seconds] : finished) {
    auto& [sum, count] = by_variant[VariantOfKind(kind)];
    for (double s : seconds) {
      if (s <= 0) continue;
      all += s, ++n;
      sum += s, ++count;
    }
  }
  auto cost = [&](const std::string& kind) {
    const auto it = finished.find(kind);
    if (it != finished.end() && !it->second.empty()) {
      return std::accumulate(it->second.begin(), it->second.end(), 0.0) / static_cast<double>(it->second.size());
    }
    const auto v = by_variant.find(VariantOfKind(kind));
    if (v != by_variant.end() && v->second.second > 0) return v->second.first / v->second.second;
    return n > 0 ? all / n : kUnknown;
  };
  double left = 0;
  for (const std::string& kind : pending) left += cost(kind);
  for (const auto& [kind, so_far] : running) {
    const double c = cost(kind);
    left += std::isnan(c) ? c : std::max(0.0, c - so_far);  // std::max would drop a NaN
  }
  return left / jobs;  // NaN where some run's cost is unknown
}

absl::StatusOr<ExecutionSummary> ExecuteWork(std::vector<WorkItem> items, const RunnerOptions& common,
                                             const std::string& label) {
  ExecutionSummary summary;
  // The ETA from what the finished runs of each kind took (EstimateSecondsLeft):
  // those of earlier sittings from their records, this sitting's as they end.
  auto kind_of = [](const WorkItem& w) { return absl::StrCat(w.out_dir, "|", w.run->variant); };
  std::map<std::string, std::vector<double>> finished_seconds;
  std::vector<WorkItem> unfinished;
  for (WorkItem& w : items) {
    if (StateOf(w.out_dir, *w.run) == RunState::kFinished) {
      ++summary.reused;
      if (auto seconds = reports::FinishedRunJobSeconds(w.out_dir, w.run->dir); seconds.ok()) {
        finished_seconds[kind_of(w)].push_back(*seconds);
      }
    } else {
      unfinished.push_back(std::move(w));
    }
  }
  if (unfinished.empty()) return summary;
  if (common.train_binary.empty() || !Exists(common.train_binary)) {
    return absl::FailedPreconditionError(absl::StrCat("training binary not found: '", common.train_binary, "'"));
  }
  for (const WorkItem& w : unfinished) {
    if (!w.run->dqn.is_null() && (common.dqn_binary.empty() || !Exists(common.dqn_binary))) {
      return absl::FailedPreconditionError(
          absl::StrCat(w.run->dir, " has a DQN step but the DQN binary was not found: '", common.dqn_binary, "'"));
    }
  }
  std::deque<WorkItem> pending;
  for (WorkItem& w : SharedStagesFirst(std::move(unfinished))) pending.push_back(std::move(w));
  Progress progress(label, static_cast<int64_t>(pending.size()), "runs", common.progress_interval_s);
  // A pool of several experiments (the suite) names a running run by its
  // experiment's directory too: both may have a "carnet128/s0-...".
  const bool several_experiments = std::any_of(pending.begin(), pending.end(), [&](const WorkItem& w) {
    return w.out_dir != pending.front().out_dir;
  });
  // A run's process: its training, or then its DQN step on `train_dir`.
  struct Job {
    WorkItem item;
    RunnerOptions options;  // `common` with this run's output directory
    bool dqn = false;
    std::string train_dir;  // relative to the output directory
    double started = 0;      // this process's start (MonotonicSeconds)
    double run_started = 0;  // the run's first process's start (its DQN step keeps it)
  };
  std::map<pid_t, Job> running;
  // A run is not started while a running training shares one of its
  // stages: it would only wait on that stage's lock, holding a slot.
  auto blocked = [&](const WorkItem& w) {
    for (const auto& [pid, job] : running) {
      if (job.dqn) continue;
      for (const std::string& id : w.run->stage_ids) {
        const auto& ids = job.item.run->stage_ids;
        if (std::find(ids.begin(), ids.end(), id) != ids.end()) return true;
      }
    }
    return false;
  };
  int done = 0;
  int interrupted = 0;
  const int jobs = std::clamp(common.jobs, 1, kMaxLocalJobs);
  progress.SetEta([&] {
    std::vector<std::string> left;
    for (const WorkItem& w : pending) left.push_back(kind_of(w));
    std::vector<std::pair<std::string, double>> now_running;
    const double now = MonotonicSeconds();
    for (const auto& [pid, job] : running) now_running.emplace_back(kind_of(job.item), now - job.run_started);
    return EstimateSecondsLeft(left, now_running, finished_seconds, jobs);
  });
  summary.jobs = jobs;
  const double pool_start = MonotonicSeconds();
  // Job-seconds until `now`, the running processes' so far included.
  auto busy_seconds = [&](double now) {
    double busy = summary.job_seconds;
    for (const auto& [pid, job] : running) busy += now - job.started;
    return busy;
  };
  // Job-seconds / (wall seconds x jobs).
  auto utilisation = [&] {
    const double now = MonotonicSeconds();
    return now > pool_start ? busy_seconds(now) / ((now - pool_start) * jobs) : 0.0;
  };
  // The sitting's record: rewritten every sitting_record_interval_s while it runs
  // ("ended": false, the running processes' seconds so far counted), so a
  // sitting killed outright (SIGKILL, a machine taken away) still leaves
  // its time; ended (also by a signal) once the pool stops.
  const std::string earlier_sittings =
      common.sittings_log.empty() ? "" : ReadFile(common.sittings_log).value_or("");
  auto record_sitting = [&](bool ended) -> absl::Status {
    const double now = MonotonicSeconds();
    summary.wall_seconds = now - pool_start;
    if (common.sittings_log.empty()) return absl::OkStatus();
    const double job_seconds = busy_seconds(now);
    const Json line{{"label", label},
                    {"jobs", jobs},
                    {"wall_seconds", summary.wall_seconds},
                    {"job_seconds", job_seconds},
                    {"utilisation", summary.wall_seconds > 0 ? job_seconds / (summary.wall_seconds * jobs) : 0.0},
                    {"longest_run", summary.longest_run},
                    {"longest_run_seconds", summary.longest_run_seconds},
                    {"trained", summary.trained},
                    {"reused", summary.reused},
                    {"failed", summary.failures.size()},
                    {"stopped", local_stop.load()},
                    {"ended", ended}};
    return WriteFileAtomically(common.sittings_log, earlier_sittings + line.dump() + "\n");
  };
  double last_record = pool_start;
  auto record_sitting_now_and_then = [&] {
    if (MonotonicSeconds() - last_record < common.sitting_record_interval_s) return;
    last_record = MonotonicSeconds();
    if (absl::Status s = record_sitting(/*ended=*/false); !s.ok()) {
      std::fprintf(stderr, "runner: the sitting's record: %s\n", s.ToString().c_str());
    }
  };
  StopChildrenOnSignals();
  while ((!pending.empty() && !local_stop.load()) || !running.empty()) {
    while (static_cast<int>(running.size()) < jobs && !local_stop.load()) {
      auto next = std::find_if(pending.begin(), pending.end(), [&](const WorkItem& w) { return !blocked(w); });
      if (next == pending.end()) break;
      Job job{*next, common, false, ""};
      pending.erase(next);
      job.options.out_dir = job.item.out_dir;
      job.started = job.run_started = MonotonicSeconds();
      ASSIGN_OR_RETURN(std::vector<std::string> command, TrainCommand(*job.item.run, job.options));
      auto pid = Spawn(command, LogOf(job.options, *job.item.run));
      if (!pid.ok()) return pid.status();
      WatchLocalChild(*pid);
      running[*pid] = std::move(job);
    }
    if (running.empty()) break;  // stopped before anything started
    // Meanwhile the progress line names each running run and its log's last
    // line: a run can train for an hour between two finished runs.
    auto running_tail = [&] {
      std::string tail = absl::StrCat(summary.failures.size(), " failed | utilisation ",
                                      static_cast<int>(std::lround(100 * utilisation())), "% | running:");
      for (const auto& [pid, job] : running) {
        std::filesystem::path experiment_dir(job.item.out_dir);
        if (!experiment_dir.has_filename()) experiment_dir = experiment_dir.parent_path();  // a trailing "/"
        const std::string where = several_experiments ? experiment_dir.filename().string() + "/" : "";
        absl::string_view dir = job.item.run->dir;
        absl::ConsumePrefix(&dir, "runs/");
        absl::StrAppend(&tail, " ", where, dir, " ", LastLogLine(LogOf(job.options, *job.item.run)), ";");
      }
      tail.pop_back();
      return tail;
    };
    int status = 0;
    // The tail reads every running run's log: built only for the lines printed.
    const pid_t pid = WaitCallingMeanwhile(&status, [&] {
      progress.Update(done, running_tail);
      record_sitting_now_and_then();
    });
    if (pid < 0) return absl::InternalError("wait() failed with runs outstanding");
    ForgetLocalChild(pid);
    auto it = running.find(pid);
    if (it == running.end()) continue;
    Job job = std::move(it->second);
    running.erase(it);
    const double ended = MonotonicSeconds();
    summary.job_seconds += ended - job.started;
    // A run's whole time, its training and DQN step, once it has no step left.
    auto run_ended = [&] {
      // Its records' time where they are readable (0 for a run that trained
      // nothing), as for the runs finished before the sitting; else its wall time.
      const auto recorded = reports::FinishedRunJobSeconds(job.options.out_dir, job.item.run->dir);
      finished_seconds[kind_of(job.item)].push_back(recorded.ok() ? *recorded : ended - job.run_started);
      if (ended - job.run_started > summary.longest_run_seconds) {
        summary.longest_run_seconds = ended - job.run_started;
        summary.longest_run = absl::StrCat(job.options.out_dir, "/", job.item.run->dir);
      }
    };
    const PlannedRun& run = *job.item.run;
    const std::string log = LogOf(job.options, run);
    const std::string where = absl::StrCat(job.options.out_dir, "/", run.dir);
    if (local_stop.load() && WIFEXITED(status) && WEXITSTATUS(status) == kRequeueExit) {
      ++interrupted;  // stopped at its checkpoint on the runner's signal
      continue;
    }
    if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0)) {
      summary.failures.push_back(absl::StrCat(where, job.dqn ? ": DQN failed (" : ": training failed (",
                                              WIFEXITED(status) ? absl::StrCat("exit ", WEXITSTATUS(status))
                                                                : absl::StrCat("signal ", WTERMSIG(status)),
                                              "), see ", log));
    } else if (job.dqn) {
      RETURN_IF_ERROR(WriteOutcome(run, job.train_dir, job.options));
      ++summary.trained;
      run_ended();
    } else if (auto rel = FinishedDirFromLog(log, job.options.out_dir); !rel.ok()) {
      summary.failures.push_back(absl::StrCat(where, ": ", rel.status().message()));
    } else if (!run.dqn.is_null()) {
      // The DQN step on the finished training run; it resumes by itself.
      ASSIGN_OR_RETURN(std::vector<std::string> command, DqnCommand(run, *rel, job.options));
      if (local_stop.load()) {
        ++interrupted;  // its DQN step starts on the next start
        continue;
      }
      auto dqn_pid = Spawn(command, log);
      if (!dqn_pid.ok()) return dqn_pid.status();
      WatchLocalChild(*dqn_pid);
      job.dqn = true;
      job.train_dir = *rel;
      job.started = MonotonicSeconds();
      running[*dqn_pid] = std::move(job);
      continue;
    } else {
      RETURN_IF_ERROR(WriteOutcome(run, *rel, job.options));
      ++summary.trained;
      run_ended();
    }
    ++done;
    progress.Update(done, absl::StrCat(summary.failures.size(), " failed"));
  }
  RETURN_IF_ERROR(record_sitting(/*ended=*/true));
  if (local_stop.load()) {
    return absl::CancelledError(absl::StrCat("stopped by a signal: ", interrupted,
                                             " run(s) stopped at their checkpoints, ", pending.size(),
                                             " not started, ", summary.trained,
                                             " finished; the same command resumes them"));
  }
  progress.Finish(absl::StrCat(summary.trained, " trained, ", summary.reused, " reused, ", summary.failures.size(),
                               " failed; ", summary.DescribeTime()));
  return summary;
}

std::string ExecutionSummary::DescribeTime() const {
  return absl::StrFormat(
      "%.2f job-hours in %.2f h of wall time on %d slot%s: utilisation %.0f%%; longest run %.2f h (%s)",
      job_seconds / 3600, wall_seconds / 3600, jobs, jobs == 1 ? "" : "s", 100 * Utilisation(),
      longest_run_seconds / 3600, longest_run.empty() ? "none finished" : longest_run);
}

namespace {

// The step's binary while RunStep waits for it, for the SIGTERM handler.
std::atomic<pid_t> step_child{0};
std::atomic<bool> step_stop{false};

void PassOnTerm(int) {
  step_stop.store(true);
  const pid_t child = step_child.load();
  if (child > 0) kill(child, SIGTERM);
}

// Runs `argv` to its end, SIGTERM passed on; Unavailable when it stopped with
// its checkpoint (exit kRequeueExit) or was asked to before it started.
absl::Status RunPassingOnTerm(const std::vector<std::string>& argv, const std::string& what, const std::string& log) {
  struct sigaction action = {};
  action.sa_handler = PassOnTerm;
  action.sa_flags = SA_RESTART;  // blocking reads and waits carry on
  sigaction(SIGTERM, &action, nullptr);
  if (step_stop.load()) return absl::UnavailableError(absl::StrCat(what, ": stopped before it started"));
  ASSIGN_OR_RETURN(pid_t pid, Spawn(argv, log));
  step_child.store(pid);
  if (step_stop.load()) kill(pid, SIGTERM);  // a signal between Spawn and store
  int status = 0;
  pid_t got = 0;
  while ((got = waitpid(pid, &status, 0)) < 0 && errno == EINTR) {
  }
  step_child.store(0);
  if (got < 0) return absl::InternalError(absl::StrCat("waitpid failed for ", what));
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return absl::OkStatus();
  if (WIFEXITED(status) && WEXITSTATUS(status) == kRequeueExit) {
    return absl::UnavailableError(absl::StrCat(what, " stopped on SIGTERM with its checkpoint, see ", log));
  }
  return absl::InternalError(absl::StrCat(what, " failed (",
                                          WIFEXITED(status) ? absl::StrCat("exit ", WEXITSTATUS(status))
                                                            : absl::StrCat("signal ", WTERMSIG(status)),
                                          "), see ", log));
}

// <run>/slurm_<step>.json: which job ran the step, where, with which binaries.
absl::Status WriteJobRecord(const PlannedRun& run, const std::string& step, const RunnerOptions& options) {
  auto env = [](const char* name) -> Json {
    const char* v = std::getenv(name);
    return v == nullptr ? Json() : Json(v);
  };
  const Json record{{"step", step},
                    {"job_id", env("SLURM_JOB_ID")},
                    {"array_job_id", env("SLURM_ARRAY_JOB_ID")},
                    {"array_task_id", env("SLURM_ARRAY_TASK_ID")},
                    {"restart_count", env("SLURM_RESTART_COUNT")},
                    {"node", env("SLURMD_NODENAME")},
                    {"bin_dir", options.bin_dir}};
  return WriteFileAtomically(absl::StrCat(RunDir(options, run), "/slurm_", step, ".json"), record.dump(2) + "\n");
}

}  // namespace

absl::Status RunStep(const Plan& plan, int index, const std::string& step, const RunnerOptions& options) {
  if (index < 0 || index >= static_cast<int>(plan.runs.size())) {
    return absl::InvalidArgumentError(absl::StrCat("--task=", step, ":", index, ": the plan has ", plan.runs.size(),
                                                   " runs (0 to ", plan.runs.size() - 1, ")"));
  }
  const PlannedRun& run = plan.runs[index];
  if (step != "train" && step != "dqn") return absl::InvalidArgumentError(absl::StrCat("--task: unknown step '", step, "'"));
  if (step == "dqn" && run.dqn.is_null()) {
    return absl::InvalidArgumentError(absl::StrCat("--task=dqn:", index, ": ", run.dir, " has no DQN step"));
  }
  if (StateOf(options.out_dir, run) == RunState::kFinished) {
    std::printf("%s: already finished\n", run.dir.c_str());
    return absl::OkStatus();
  }
  const std::string log = LogOf(options, run);
  std::printf("%s: %s step, log %s\n", run.dir.c_str(), step.c_str(), log.c_str());
  std::fflush(stdout);
  if (step == "train") {
    ASSIGN_OR_RETURN(std::vector<std::string> command, TrainCommand(run, options));
    RETURN_IF_ERROR(WriteJobRecord(run, step, options));
    RETURN_IF_ERROR(RunPassingOnTerm(command, absl::StrCat(run.dir, ": training"), log));
    ASSIGN_OR_RETURN(std::string rel, FinishedDirFromLog(log, options.out_dir));
    if (run.dqn.is_null()) RETURN_IF_ERROR(WriteOutcome(run, rel, options));
    return absl::OkStatus();
  }
  // The DQN step needs the training step's run directory, from its log.
  ASSIGN_OR_RETURN(std::string rel, FinishedDirFromLog(log, options.out_dir));
  ASSIGN_OR_RETURN(std::vector<std::string> command, DqnCommand(run, rel, options));
  RETURN_IF_ERROR(WriteJobRecord(run, step, options));
  RETURN_IF_ERROR(RunPassingOnTerm(command, absl::StrCat(run.dir, ": DQN"), log));
  return WriteOutcome(run, rel, options);
}

}  // namespace carnet::experiments
