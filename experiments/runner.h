// Carries out a Plan: builds the datasets it lacks (by recipe hash, through
// the data tools), runs the training runs that have not finished through the
// training engine's binary (--jobs at a time; an interrupted run is started
// again with the same spec and the engine resumes it from its checkpoint),
// and records each finished run's directory in <run>/outcome.json for
// //reports:render. A run with a DQN step (PlannedRun::dqn) then runs
// //rl:train_dqn on the finished training run, in <run>/dqn, and that
// directory is the one outcome.json names (its result.json and metrics.csv
// read like a training run's); the training run directory is kept there as
// "train_run_dir".
#ifndef CARNET_EXPERIMENTS_RUNNER_H_
#define CARNET_EXPERIMENTS_RUNNER_H_

#include <map>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "experiments/planner.h"

namespace carnet::experiments {

enum class RunState {
  kNew,          // nothing on disk yet
  kInterrupted,  // started (run_spec.json written) but not finished
  kFinished,     // outcome.json names a run directory whose result.json is finished
};
RunState StateOf(const std::string& out_dir, const PlannedRun& run);
const char* RunStateName(RunState state);

struct RunnerOptions {
  std::string out_dir;                       // absolute
  int jobs = 1;
  std::string train_binary;                  // //train:run
  std::string dqn_binary;                    // //rl:train_dqn, for runs with a DQN step (PlannedRun::dqn)
  std::map<std::string, std::string> tools;  // data tool -> binary, e.g. "synthetic" -> .../data/make_synthetic
  std::string bin_dir;                       // the staged binaries of a Slurm job, for its record; empty locally
  // //train:run --stage_store: stages shared between runs by content
  // (train/stage_store.h), <data_root>/stages; empty (--no_reuse): each run
  // trains all its stages.
  std::string stage_store;
  // Seconds between the progress lines written to a log (stderr not a
  // terminal); while runs train, each line ends with their latest log line.
  double progress_interval_s = 30;
  // Non-empty: ExecuteWork appends one JSON line per sitting here (also when
  // stopped by a signal): its wall time, job-seconds, utilisation and
  // longest run, so that a long suite's time explains itself. While the
  // sitting runs its line is rewritten every sitting_record_interval_s
  // ("ended": false), so a sitting killed outright still leaves its time.
  std::string sittings_log;
  double sitting_record_interval_s = 60;
};

// The command line a data tool gets: --out=<dir> then --<key>=<value> for
// each recipe arg in key order (lists joined by commas).
std::vector<std::string> DatasetCommand(const std::string& binary, const DatasetPlan& dataset, const std::string& out);

// Builds every non-external dataset without a manifest.json, into
// <dir>.building first and renamed when the tool succeeded; the recipe is kept
// beside it as <dir>.recipe.json. An external dataset must already exist.
absl::Status BuildDatasets(const Plan& plan, const RunnerOptions& options);
absl::Status BuildDataset(const DatasetPlan& dataset, const RunnerOptions& options);

// What the Slurm launcher's jobs run (experiments/slurm_scripts.h), one step
// of plan run `index` in this process, blocking: "train" trains it (and
// records outcome.json when it has no DQN step), "dqn" runs the DQN step on
// the finished training run. A finished step returns at once. A SIGTERM to
// this process is passed on to the step's binary; when that binary then
// stops with its checkpoint, the result is Unavailable (the job requeues).
// <run>/slurm_<step>.json records the Slurm job, host and staged binaries.
absl::Status RunStep(const Plan& plan, int index, const std::string& step, const RunnerOptions& options);

struct ExecutionSummary {
  int reused = 0;   // already finished
  int trained = 0;  // finished now (new or resumed)
  std::vector<std::string> failures;  // "<run dir>: <why>, see <log>"
  // This sitting's time: the pool's wall seconds, the seconds its processes
  // ran (summed over jobs), and the longest run (training and its DQN step):
  // the wall time is at least job_seconds / jobs and at least the longest
  // run (the critical path of independent runs).
  int jobs = 1;
  double wall_seconds = 0, job_seconds = 0;
  double longest_run_seconds = 0;
  std::string longest_run;
  double Utilisation() const { return wall_seconds > 0 ? job_seconds / (wall_seconds * jobs) : 0; }
  std::string DescribeTime() const;  // "0.52 job-hours in 0.28 h on 2 slots: utilisation 93%; longest run ..."
};

// Writes experiment.json, then runs what is not finished.
absl::StatusOr<ExecutionSummary> ExecuteRuns(const Plan& plan, const RunnerOptions& options);

// A planned run and the output directory of its experiment.
struct WorkItem {
  const PlannedRun* run;
  std::string out_dir;
};
// Runs the unfinished `items` (of one or several experiments), `options.jobs`
// at a time, as one pool with one progress line: runs that introduce a
// shared stage first, and no run while a running one trains a stage it
// shares (it would wait on that stage's lock). options.out_dir is ignored.
absl::StatusOr<ExecutionSummary> ExecuteWork(std::vector<WorkItem> items, const RunnerOptions& options,
                                             const std::string& label);

// The pool's ETA, in seconds: each pending run costs the mean time of the
// finished runs of the same kind (`finished`: kind -> their job-seconds, from
// their records (reports::FinishedRunJobSeconds), else a run's wall time; a
// kind is "<experiment>|<variant>"), else of the same variant
// in other experiments, else of all finished runs, these two fallbacks
// without the runs that trained nothing (0 s: every stage from the store);
// each running one that less its time so far (`running`: kind, seconds);
// the sum over `jobs` slots. Runs differ a hundredfold in cost (a reused
// pipeline, a DQN run), so runs per second says little. NaN while some
// run's cost has no estimate (no run that trained has finished).
double EstimateSecondsLeft(const std::vector<std::string>& pending,
                           const std::vector<std::pair<std::string, double>>& running,
                           const std::map<std::string, std::vector<double>>& finished, int jobs);
// The variant of an ETA kind: what follows its last '|'.
std::string VariantOfKind(const std::string& kind);

// The number of distinct stages of the plans' runs (by PlannedRun::stage_ids).
int DistinctStages(const std::vector<const Plan*>& plans);

// Which shared stage (train/stage_store.h key) the finished runs of `items`
// took from the store and which run trained it, from their run.json
// "shared_stages".
struct StageLedger {
  std::map<std::string, std::vector<std::string>> trained_by;  // key -> training run dirs that trained it
  std::map<std::string, int> users;                            // key -> runs that used it
  // "<n> distinct stages in <m> runs: <t> trained here, <p> from the store before; <list of keys trained twice>".
  std::string Describe() const;
  // Keys trained by more than one run (a reuse that failed).
  std::vector<std::string> TrainedTwice() const;
  Json ToJson() const;
};
absl::StatusOr<StageLedger> ReadStageLedger(const std::vector<WorkItem>& items);

// Writes <out>/experiment.json atomically.
absl::Status WriteRecord(const Plan& plan, const std::string& out_dir);

}  // namespace carnet::experiments

#endif  // CARNET_EXPERIMENTS_RUNNER_H_
