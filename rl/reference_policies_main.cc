// The reference drivers of rl/reference_policies.h (autopilot, autopilot
// through the 9 action classes, uniformly random) on the env and evaluation
// seeds of a DQN config, outside a DQN run (every DQN run writes the same
// rows into its reference_policies.json):
//   bazel run //rl:reference_policies -- --config=RUN/dqn_config.json --out=/tmp/reference.json
// Prints one line per driver and writes the rows as JSON (write then rename).
#include <cstdio>
#include <cstdlib>
#include <string>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/strings/str_cat.h"
#include "core/atomic_file.h"
#include "core/status_macros.h"
#include "core/user_path.h"
#include "nlohmann/json.hpp"
#include "rl/dqn_config.h"
#include "rl/reference_policies.h"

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
  ASSIGN_OR_RETURN(Json results, rl::EvaluateReferencePolicies(config.env, config.eval_seeds, absl::GetFlag(FLAGS_seed)));
  for (const Json& row : results.at("rows")) {
    const Json& m = row.at("metrics");
    std::printf("%-18s mean episode reward %9.2f  length %6.1f  route completion %.3f\n",
                row.at("id").get<std::string>().c_str(), m.at("mean_eval_reward").get<double>(),
                m.at("mean_length").get<double>(), m.at("mean_route_completion").get<double>());
  }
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
