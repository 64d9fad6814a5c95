// The cluster side of --launcher=slurm: staging the binaries the jobs run,
// asking Slurm (sinfo, sbatch through submit.sh, squeue, scontrol) and the
// per-run status table. The scripts themselves are experiments/slurm_scripts.h.
#ifndef CARNET_EXPERIMENTS_SLURM_LAUNCHER_H_
#define CARNET_EXPERIMENTS_SLURM_LAUNCHER_H_

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "experiments/planner.h"

namespace carnet::experiments {

// The files of a runfiles tree the jobs need, relative to its root: the
// runner, //train:run, //rl:train_dqn, the data tools, published.json and
// the simulator's towns and appearances (read relative to the working
// directory).
std::vector<std::string> StagedFiles(const std::string& runfiles);

// Copies StagedFiles(runfiles) into <slurm_dir>/bin/<16 hex digits over their
// names and bytes>, laid out as a runfiles tree, and returns that directory;
// one already there is reused. Jobs run from it, so rebuilding the workspace
// while they queue changes nothing, and the directory's name names the build.
absl::StatusOr<std::string> StageBinaries(const std::string& runfiles, const std::string& slurm_dir);

// Runs `command` with /bin/sh and returns its stdout; an error naming the
// command, its exit status and its output when it fails.
absl::StatusOr<std::string> Shell(const std::string& command);

// Nodes in `partition` (the default partition when empty), from sinfo.
absl::StatusOr<int> PartitionNodes(const std::string& partition);

// With more than one node, a path under /tmp, /var/tmp or /dev/shm is local
// to each node: an error naming the flag and the path. `paths`: (flag, path).
absl::Status CheckSharedPaths(const std::vector<std::pair<std::string, std::string>>& paths, int nodes);

// squeue's jobs (array tasks one by one, "<job>_<task>") -> state, e.g.
// "PENDING", "RUNNING".
absl::StatusOr<std::map<std::string, std::string>> QueueStates();
std::map<std::string, std::string> ParseQueue(const std::string& squeue_output);

// Polls squeue until no job or task of `job_ids` is left in the queue.
absl::Status WaitForJobs(const std::vector<std::string>& job_ids, int poll_seconds);

// <slurm_dir>/jobs.json: the last submission (job name -> id, and which
// plan runs its arrays hold).
struct SlurmRecord {
  std::map<std::string, std::string> jobs;
  std::vector<int> train, dqn;
};
absl::Status WriteSlurmRecord(const std::string& slurm_dir, const SlurmRecord& record);
absl::StatusOr<SlurmRecord> ReadSlurmRecord(const std::string& slurm_dir);  // NotFound when never submitted

// One row per run: variant, seed, state and where to look. The state is
// "finished" (from the run directory), "running" / "pending" (its array task
// in the queue, with the step), "failed" (submitted, not finished, no longer
// queued; with Slurm's state when scontrol still knows the task), or the
// local "new" / "interrupted" for runs never submitted. `task_states`:
// "<job id>_<index>" -> final Slurm state, for tasks no longer queued.
std::string StatusTable(const Plan& plan, const std::string& out_dir, const SlurmRecord* record,
                        const std::map<std::string, std::string>& queue,
                        const std::map<std::string, std::string>& task_states, int* unfinished);

// scontrol's JobState (and ExitCode) of a job or task it still remembers;
// empty when it does not.
std::string ScontrolState(const std::string& job);

}  // namespace carnet::experiments

#endif  // CARNET_EXPERIMENTS_SLURM_LAUNCHER_H_
