// The DQN training config as data (SPEC 4, paper Table V): a JSON document
// resolved against DqnTrainingDefaults() (the paper's values; the rl_reward
// experiment's profiles patch them). Unknown keys and wrong types are errors
// naming the file and the key path; ranges are checked.
#ifndef CARNET_RL_DQN_CONFIG_H_
#define CARNET_RL_DQN_CONFIG_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "envs/driving_env.h"
#include "nlohmann/json.hpp"
#include "rl/dqn_agent.h"
#include "rl/frame_window.h"

namespace carnet::rl {

using Json = nlohmann::json;

struct DqnTrainingConfig {
  uint64_t seed = 1;
  int threads = 1;
  int64_t total_steps = 500000;        // SPEC 4
  int64_t eval_period = 25000;         // K agent steps between evaluations
  std::vector<uint64_t> eval_seeds;    // M episodes per evaluation, always these
  int64_t checkpoint_period = 5000;
  bool warm_start = false;             // the head starts from the imitation head
  double exploration_fraction = 0.1;   // epsilon decays over this fraction of total_steps
                                       // (stable-baselines'); beta anneals over the whole run
  int strip_frames = 8;
  FrameWindowConfig window;
  envs::EnvConfig env;
  DqnConfig dqn;
  Json resolved;  // the whole resolved document
};

// Every key with its default (the paper's scale). Each key is spelled once, in
// dqn_config.cc's table, which writes this document and parses against it.
const Json& DqnTrainingDefaults();

// Resolves `document` against the defaults (unknown keys and wrong types are
// errors naming `origin` and the key path) and checks the ranges.
absl::StatusOr<DqnTrainingConfig> ParseDqnTrainingConfig(const Json& document, const std::string& origin);

}  // namespace carnet::rl

#endif  // CARNET_RL_DQN_CONFIG_H_
