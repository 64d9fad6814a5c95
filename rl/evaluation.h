// The evaluation protocol of the driving agent: M episodes, one per seed of
// a fixed list (the same list for every run and every backbone, so numbers
// compare), each driven greedily until the env ends it (collision, leaving
// the lane, the goal or its step limit). The reported number is the mean
// episode reward, with the reward's terms summed per episode and averaged,
// the mean episode length and the mean route completion.
#ifndef CARNET_RL_EVALUATION_H_
#define CARNET_RL_EVALUATION_H_

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <ATen/core/Tensor.h>

#include "absl/status/statusor.h"
#include "envs/driving_env.h"
#include "nlohmann/json.hpp"
#include "rl/observation_pipeline.h"

namespace carnet::rl {

struct EpisodeStats {
  uint64_t seed = 0;
  envs::RewardTerms reward;  // each term summed over the episode; total = the episode reward
  int64_t length = 0;        // env steps
  double route_completion = 0;  // route progress / route length at the end, in [0, 1]
  std::string done_reason;
};

struct EvalSummary {
  int64_t agent_step = 0;   // training steps done when it ran
  envs::RewardTerms mean;   // per-term means over the episodes; mean.total = mean episode reward
  double mean_length = 0;
  double mean_route_completion = 0;
  std::vector<EpisodeStats> episodes;
};

// The chosen action for the head's input (e.g. DqnAgent::Greedy).
using Policy = std::function<int64_t(const at::Tensor& features)>;

// Runs one episode per seed on `env` through `pipeline`. When `frames` is
// given, it receives the front-camera frames (env size, grayscale) of the
// first episode, one per step, for a strip of the episode.
absl::StatusOr<EvalSummary> Evaluate(envs::DrivingEnv& env, ObservationPipeline& pipeline, const Policy& policy,
                                     const std::vector<uint64_t>& seeds, int64_t agent_step,
                                     std::vector<std::vector<uint8_t>>* frames = nullptr);

// The controls for the env's current state, for drivers that need no
// backbone (the autopilot, a random policy): reference points for the
// agent's numbers on the same seeds.
using ControlPolicy = std::function<envs::Controls(const envs::DrivingEnv& env)>;

// The same protocol as Evaluate with such a driver.
absl::StatusOr<EvalSummary> EvaluateControls(envs::DrivingEnv& env, const ControlPolicy& policy,
                                             const std::vector<uint64_t>& seeds);

// Term names in a fixed order (collision, speed, fast, out, steer, lateral,
// constant, total) and their values: for JSON, CSV and tables.
std::vector<std::string> RewardTermNames();
std::vector<double> RewardTermValues(const envs::RewardTerms& terms);

nlohmann::json EvalSummaryJson(const EvalSummary& summary);

}  // namespace carnet::rl

#endif  // CARNET_RL_EVALUATION_H_
