// Reference drivers under the DQN's reward and evaluation episodes
// (rl/evaluation.h EvaluateControls on the same env config and seeds), so a
// table can show where the agents stand between them:
//   autopilot          the simulator's own continuous controls: the expert
//                      that records the datasets
//   autopilot_classes  the autopilot's controls mapped to the 9 action
//                      classes and back: the best an agent that imitates it
//                      perfectly in the agent's actions can do
//   random             uniform over the 9 actions, from `random_seed`
// The result is the reference-rows file the reports read (CONTRACTS.md, DQN
// run directory, reference_policies.json):
//   {"rows": [{"id", "model", "seed"? (random only), "metrics": {as a DQN
//              result.json's "metrics"}, "evaluation": EvalSummaryJson}]}
#ifndef CARNET_RL_REFERENCE_POLICIES_H_
#define CARNET_RL_REFERENCE_POLICIES_H_

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "envs/driving_env.h"
#include "nlohmann/json.hpp"

namespace carnet::rl {

inline constexpr char kReferencePoliciesFile[] = "reference_policies.json";

// The headline numbers of one evaluation (an EvalSummaryJson) under the keys
// of a DQN result.json's "metrics": mean_eval_reward and best_eval_reward
// (the same: one evaluation), mean_length, mean_route_completion and
// reward_<term>.
nlohmann::json EvalMetrics(const nlohmann::json& evaluation);

// Evaluates the three drivers on `env` (rendering is switched off: they read
// the state) with one episode per seed of `seeds`.
absl::StatusOr<nlohmann::json> EvaluateReferencePolicies(envs::EnvConfig env, const std::vector<uint64_t>& seeds,
                                                         uint64_t random_seed);

}  // namespace carnet::rl

#endif  // CARNET_RL_REFERENCE_POLICIES_H_
