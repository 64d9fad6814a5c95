// The DQN evaluation protocol (rl/evaluation.h) driven by policies that need
// no backbone, on the seeds and env of a DQN config: reference points for
// the agent's mean episode reward.
//   bazel run //rl:reference_policies -- --config=RUN/dqn_config.json --out=/tmp/reference.json
// Policies: "autopilot" (the simulator's own continuous controls, what the
// datasets record), "autopilot_classes" (the autopilot's controls mapped to
// the 9 action classes and back to the agent's discrete controls: the best
// an agent that imitates the autopilot perfectly can do), "random" (uniform
// over the 9 actions, seeded by --seed). Prints one line per policy and
// writes them as JSON (write then rename).
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/strings/str_cat.h"
#include "core/atomic_file.h"
#include "core/status_macros.h"
#include "data/action_classes.h"
#include "envs/driving_env.h"
#include "envs/vehicle.h"
#include "nlohmann/json.hpp"
#include "rl/dqn_training.h"
#include "rl/evaluation.h"
#include "core/user_path.h"

ABSL_FLAG(std::string, config, "", "DQN config (JSON, rl/dqn_training.h), e.g. a run's dqn_config.json; empty: the paper's");
ABSL_FLAG(std::string, out, "", "JSON file for the results (optional)");
ABSL_FLAG(uint64_t, seed, 0, "seed of the random policy's stream");

namespace {

using Json = nlohmann::json;

absl::Status Run() {
  using namespace carnet;
  const std::string config_path = carnet::FromCallerDirectory(absl::GetFlag(FLAGS_config));
  Json document = Json::object();
  if (!config_path.empty()) {
    ASSIGN_OR_RETURN(const std::string text, ReadFile(config_path));
    document = Json::parse(text, nullptr, false);
    if (document.is_discarded()) return absl::InvalidArgumentError(absl::StrCat(config_path, ": not valid JSON"));
  }
  ASSIGN_OR_RETURN(const rl::DqnTrainingConfig config,
                   rl::ParseDqnTrainingConfig(document, config_path.empty() ? "defaults" : config_path));
  envs::EnvConfig env_config = config.env;
  env_config.render = false;  // the drivers read the state, not the cameras
  // 0 means "the backbone's input size" for an agent; nothing is drawn here.
  if (env_config.width == 0) env_config.width = env_config.height = 64;
  ASSIGN_OR_RETURN(auto env, envs::DrivingEnv::Create(env_config));

  std::mt19937_64 random(absl::GetFlag(FLAGS_seed));
  const std::vector<std::pair<std::string, rl::ControlPolicy>> policies = {
      {"autopilot", [](const envs::DrivingEnv& e) { return e.AutopilotControls(); }},
      {"autopilot_classes",
       [](const envs::DrivingEnv& e) {
         const envs::Controls c = e.AutopilotControls();
         return envs::ActionToControls(data::ActionClass(c.throttle, c.steer, c.brake));
       }},
      {"random",
       [&random](const envs::DrivingEnv&) {
         return envs::ActionToControls(static_cast<int>(random() % data::kNumActionClasses));
       }},
  };
  Json results = Json::object();
  for (const auto& [name, policy] : policies) {
    ASSIGN_OR_RETURN(const rl::EvalSummary summary, rl::EvaluateControls(*env, policy, config.eval_seeds));
    results[name] = rl::EvalSummaryJson(summary);
    std::printf("%-18s mean episode reward %9.2f  length %6.1f  route completion %.3f\n", name.c_str(),
                summary.mean.total, summary.mean_length, summary.mean_route_completion);
  }
  results["config"] = config_path;
  results["random_seed"] = absl::GetFlag(FLAGS_seed);
  const std::string out = carnet::FromCallerDirectory(absl::GetFlag(FLAGS_out));
  if (!out.empty()) RETURN_IF_ERROR(WriteFileAtomically(out, results.dump(2) + "\n"));
  return absl::OkStatus();
}

}  // namespace

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);
  const absl::Status status = Run();
  if (!status.ok()) {
    std::fprintf(stderr, "reference_policies: %s\n", std::string(status.message()).c_str());
    return 1;
  }
  return 0;
}
