// The sbatch scripts of one Slurm submission of a plan (--launcher=slurm),
// as text, without touching the cluster:
//   dataset_<name>.sbatch  one job per dataset recipe not built yet
//   train.sbatch           one array over the runs not finished (task i = plan
//                          run i), throttled to %jobs, afterok on the datasets
//   dqn.sbatch             the DQN step of those runs that have one
//                          (rl_reward), aftercorr on train: task i after train i
//   render.sbatch          tables and figures from whatever finished,
//                          afterany on all the others
//   submit.sh              sbatch in that order with the dependencies, one
//                          "submitted <job> <id>" line per job; re-runnable
// Every job runs the staged runner (<bin_dir>/experiments/runner --task=...)
// from <bin_dir>, so a rebuild of the workspace while jobs queue changes
// nothing. Training and DQN jobs are --requeue-able: Slurm's TERM (preemption,
// scancel) or the USR1 sent --signal seconds before the time limit make the
// task stop at a step boundary with its checkpoint and exit kRequeueExit, and
// the script puts the task back into the queue while the job is still
// running (not after scancel, which leaves it COMPLETING).
#ifndef CARNET_EXPERIMENTS_SLURM_SCRIPTS_H_
#define CARNET_EXPERIMENTS_SLURM_SCRIPTS_H_

#include <map>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/stop_signal.h"

namespace carnet::experiments {

// A task's exit status for "stopped on a signal, checkpoint written: run me
// again" (EX_TEMPFAIL), what //train:run and //rl:train_dqn exit with.
inline constexpr int kRequeueExit = kStoppedExitStatus;

struct SlurmOptions {
  std::string partition;           // empty: the cluster's default partition
  std::string time;                // --time; empty: the partition's limit
  int cpus_per_task = 1;
  std::string mem;                 // --mem; empty: none asked (a node without RealMemory grants no --mem)
  std::string gres;                // --gres for training and DQN jobs, e.g. "gpu:1"; empty: none
  std::string account;             // empty: the user's default
  std::vector<std::string> extra;  // further sbatch options, verbatim, e.g. "--qos=long"
  int throttle = 0;                // the arrays' %N; 0: none
  int signal_seconds = 120;        // USR1 this long before the time limit
};

struct SlurmSubmission {
  std::string name;                     // job name prefix, e.g. "carnet-imitation_sim-smoke"
  std::string out_dir;                  // the experiment's output directory
  std::string slurm_dir;                // <out>/slurm: scripts and logs/
  std::string bin_dir;                  // staged binaries, the jobs' working directory
  std::vector<std::string> runner_args;  // flags naming the plan for the staged runner (--spec, --out, ...)
  std::vector<std::string> datasets;    // dataset names to build
  std::vector<int> train;               // plan run indices to train
  std::vector<int> dqn;                 // of those, the ones with a DQN step
};

struct SlurmFile {
  std::string name;  // file name inside slurm_dir
  std::string text;
};

// The --gres of training jobs from --slurm_gres: empty means the profile's
// default ("gpu:1" at "paper", the paper's scale; none otherwise), "none" none.
std::string ResolveGres(const std::string& flag, const std::string& profile);

// "0-2,5,7-8" plus "%<throttle>" when throttle > 0. `indices` sorted, unique.
std::string ArraySpec(const std::vector<int>& indices, int throttle);

// The job scripts and submit.sh (last) for `submission`.
std::vector<SlurmFile> SlurmScripts(const SlurmSubmission& submission, const SlurmOptions& options);

// Job name -> job id from submit.sh's output ("submitted <job> <id>" lines);
// an error when no job was submitted.
absl::StatusOr<std::map<std::string, std::string>> ParseSubmitted(const std::string& output);

// Single-quotes `s` for bash when it holds anything but [A-Za-z0-9_./:=,%@+-].
std::string ShellWord(const std::string& s);

}  // namespace carnet::experiments

#endif  // CARNET_EXPERIMENTS_SLURM_SCRIPTS_H_
