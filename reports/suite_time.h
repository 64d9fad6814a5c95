// Where a suite's time went, from its output tree alone (CONTRACTS.md):
// each experiment's job-hours (the stages its runs trained, each counted by
// the run that trained it, and their DQN steps), how much of that wall time
// was the jobs' own CPU time, the machine's load average when they started,
// and the sittings the runner recorded (sittings.jsonl). A slow suite then
// says whether it was the code or a shared machine.
#ifndef CARNET_REPORTS_SUITE_TIME_H_
#define CARNET_REPORTS_SUITE_TIME_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace carnet::reports {

struct ExperimentTime {
  std::string experiment;  // its directory below the tree
  int runs = 0;            // finished runs
  int stages_trained = 0;  // stages its runs trained (a stage reused from the store counts where it was trained)
  // A stage's job time: its epochs' seconds, or the wall time of its last
  // sitting if longer (its setup and test pass). run.json "stage_times".
  double stage_seconds = 0;
  // Over each stage's last sitting: its process's CPU seconds and wall
  // seconds (one thread each: 1.0 is a core to itself).
  double stage_cpu_seconds = 0, stage_wall_seconds = 0;
  std::vector<double> load_at_start;  // the load average as each stage started
  int dqn_runs = 0;
  double dqn_seconds = 0, dqn_cpu_seconds = 0;  // run.json "dqn_speed", every segment
};

// One stage name's epochs (ae, joint, vae, ...), from the training runs'
// metrics.jsonl rows that carry step_seconds: each epoch's wall time against
// the time of its training steps and its validation pass. A stage's first
// epoch also does its one-time set-up (a stage on frozen features encodes
// them there), so its epochs after the first are summed apart too.
struct EpochOverhead {
  std::string stage;
  int stages = 0, epochs = 0;
  double epoch_seconds = 0, work_seconds = 0;  // work: steps + validation
  double later_epoch_seconds = 0, later_work_seconds = 0;  // the epochs after each stage's first
};

struct SittingsTime {
  int sittings = 0, killed = 0;  // killed: its last record says "ended": false
  double wall_seconds = 0, job_seconds = 0;
  int jobs = 0;  // the most any sitting ran
};

struct SuiteTime {
  std::vector<ExperimentTime> experiments;
  std::vector<EpochOverhead> overhead;  // by stage name, each stage counted where it was trained
  SittingsTime sittings;  // zero when the tree has no sittings.jsonl
};

// Errors name the file and field: an unreadable run.json of a finished
// run, a stage_times entry without its numbers, a damaged metrics.jsonl or
// sittings.jsonl line.
absl::StatusOr<SuiteTime> ReadSuiteTime(const std::string& tree);

// One finished run's job-seconds (the planned directory `planned_dir` below
// experiment output `out_dir`): the stages its training run trained, as
// ExperimentTime counts them, and its DQN step. NotFound when it has not
// finished; the runner's ETA reads it for the runs finished before its
// sitting.
absl::StatusOr<double> FinishedRunJobSeconds(const std::string& out_dir, const std::string& planned_dir);

// "## Where the time went": a row per experiment and one for all, then the
// recorded sittings and the epochs' time against their steps and validation.
std::string SuiteTimeMarkdown(const SuiteTime& time);

}  // namespace carnet::reports

#endif  // CARNET_REPORTS_SUITE_TIME_H_
