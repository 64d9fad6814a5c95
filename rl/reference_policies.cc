#include "rl/reference_policies.h"

#include <random>
#include <string>
#include <utility>

#include "core/status_macros.h"
#include "data/action_classes.h"
#include "envs/vehicle.h"
#include "rl/evaluation.h"

namespace carnet::rl {

using Json = nlohmann::json;

Json EvalMetrics(const Json& evaluation) {
  Json metrics;
  metrics["mean_eval_reward"] = evaluation.at("mean_reward");
  metrics["best_eval_reward"] = evaluation.at("mean_reward");
  metrics["mean_length"] = evaluation.at("mean_length");
  metrics["mean_route_completion"] = evaluation.at("mean_route_completion");
  for (const auto& term : evaluation.at("mean_terms").items()) metrics["reward_" + term.key()] = term.value();
  return metrics;
}

absl::StatusOr<Json> EvaluateReferencePolicies(envs::EnvConfig env_config, const std::vector<uint64_t>& seeds,
                                               uint64_t random_seed) {
  env_config.render = false;
  // 0 means "the backbone's input size" for an agent; nothing is drawn here.
  if (env_config.width == 0) env_config.width = env_config.height = 64;
  ASSIGN_OR_RETURN(auto env, envs::DrivingEnv::Create(env_config));
  std::mt19937_64 random(random_seed);
  struct Driver {
    std::string id, model;
    bool seeded;
    ControlPolicy policy;
  };
  const std::vector<Driver> drivers = {
      {"autopilot", "Reference: autopilot (continuous controls; the expert that records the datasets)", false,
       [](const envs::DrivingEnv& e) { return e.AutopilotControls(); }},
      {"autopilot_classes", "Reference: autopilot through the 9 action classes", false,
       [](const envs::DrivingEnv& e) {
         const envs::Controls c = e.AutopilotControls();
         return envs::ActionToControls(data::ActionClass(c.throttle, c.steer, c.brake));
       }},
      {"random", "Reference: uniformly random over the 9 actions", true,
       [&random](const envs::DrivingEnv&) {
         return envs::ActionToControls(static_cast<int>(random() % data::kNumActionClasses));
       }},
  };
  Json rows = Json::array();
  for (const Driver& d : drivers) {
    ASSIGN_OR_RETURN(const EvalSummary summary, EvaluateControls(*env, d.policy, seeds));
    Json row = {{"id", d.id}, {"model", d.model}, {"evaluation", EvalSummaryJson(summary)}};
    row["metrics"] = EvalMetrics(row["evaluation"]);
    if (d.seeded) row["seed"] = random_seed;
    rows.push_back(std::move(row));
  }
  return Json{{"rows", rows}};
}

}  // namespace carnet::rl
