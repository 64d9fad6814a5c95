// DQN training in the driving simulator on a frozen backbone (SPEC 4, paper
// Table V), as data: a config (rl/dqn_config.h), one run seed from which
// every stream is derived (all logged in the result), and an output
// directory, with a training run's lifecycle (train/run_dir.h; config.json
// is its identity file):
//   config.json         the resolved config and where the backbone came from
//   run.json            checkout git commit, library versions, threads, host (of the first start);
//                       "builds": the stamps of every binary that trained it
//   checkpoints/        state.json + agent_<step>.pt, written atomically
//   eval_curve.csv      one row per evaluation: step, mean reward, terms, length, route completion
//   train_episodes.csv  one row per finished training episode
//   metrics.csv         the evaluations as a training run's metric rows (stage "dqn")
//   samples/evaluation/eval_episode.png   frames of one greedy evaluation episode
//   reference_policies.json   the reference drivers on the same evaluation episodes
//                       (rl/reference_policies.h): rows for the tables
//   result.json         written last ("status": "finished", "metrics": headline numbers)
// run.json also holds "peak_rss_mib" {"dqn"} and "dqn_speed" (wall time and
// agent steps/s per process, and over them); neither enters the result.
// Resume is exact: the checkpoint holds the whole agent (both heads, Adam,
// the replay buffer with its priorities, the RNGs) and the current episode's
// seed and actions, and the simulator (deterministic for a seed and a
// sequence of controls) is brought back to the same state by replaying
// those actions. A run whose result.json exists is not run again.
#ifndef CARNET_RL_DQN_TRAINING_H_
#define CARNET_RL_DQN_TRAINING_H_

#include <atomic>
#include <cstdint>
#include <string>

#include "absl/status/statusor.h"
#include "nlohmann/json.hpp"
#include "rl/dqn_config.h"
#include "rl/driving_backbone.h"

namespace carnet::rl {

struct DqnTrainingOptions {
  std::string out_dir;
  // Where the backbone came from (run dir, stage, kind, architecture, weight
  // hash): stored in config.json and the result, checked on resume.
  Json backbone_source;
  // For tests: behave as if killed right after this agent step (nothing of
  // the step is saved; the call returns Aborted). 0: never.
  int64_t stop_after_step = 0;
  // When set and true: finish the current agent step, write a checkpoint
  // there and return Cancelled; started again, the run resumes exactly.
  const std::atomic<bool>* stop = nullptr;
  bool show_progress = true;
};

struct DqnTrainingOutcome {
  Json result;
  bool already_finished = false;
  int64_t resumed_at_step = -1;  // -1: started from scratch
  Json speed;                    // run.json "dqn_speed" (null when already finished)
};

absl::StatusOr<DqnTrainingOutcome> TrainDqn(const DqnTrainingConfig& config, DrivingBackbone& backbone,
                                            const DqnTrainingOptions& options);

}  // namespace carnet::rl

#endif  // CARNET_RL_DQN_TRAINING_H_
