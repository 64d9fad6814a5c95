// DQN on a frozen CARNet or World Models backbone in the driving simulator
// (SPEC 4, paper Table V):
//   bazel run //rl:train_dqn -- --run_dir=RUN --stage=imitation --config=rl/specs/dqn_smoke.json --out=DIR
// loads the best weights of a finished stage of a //train:run directory
// (rl/run_backbone.h: its spec.json names the architecture and model
// options; the stage's kind tells CARNet from World Models), or, with --weights=FILE.pt --backbone=carnet|world_models
// --architecture=NAME, a state dict saved with core/pt_file. Started again
// with the same arguments, a killed run resumes exactly; a finished one is
// reported without training. Prints the result's headline as one JSON line.
// SIGTERM (Slurm's preemption, scancel, or the runner passing on --signal)
// makes it finish the agent step, write a checkpoint there and exit 75
// (EX_TEMPFAIL: run me again).

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "core/atomic_file.h"
#include "core/flag_checks.h"
#include "core/stop_signal.h"
#include "core/pt_file.h"
#include "core/status_macros.h"
#include "models/architecture.h"
#include "nlohmann/json.hpp"
#include "rl/dqn_training.h"
#include "rl/driving_backbone.h"
#include "rl/run_backbone.h"
#include "core/user_path.h"

ABSL_FLAG(std::string, config, "", "DQN config (JSON, see rl/dqn_training.h); empty: the paper's defaults");
ABSL_FLAG(std::string, out, "", "output directory of this DQN run");
ABSL_FLAG(std::string, run_dir, "", "finished //train:run directory holding the backbone");
ABSL_FLAG(std::string, stage, "imitation", "stage of --run_dir whose best weights are the backbone");
ABSL_FLAG(std::string, weights, "", "instead of --run_dir: a state dict (.pt) of the backbone");
ABSL_FLAG(std::string, backbone, "", "carnet or world_models (default: from the stage's kind)");
ABSL_FLAG(std::string, architecture, "", "autoencoder architecture (default: the run's model.architecture)");
ABSL_FLAG(std::string, seed, "", "run seed (a uint64); empty: the config's");
ABSL_FLAG(int64_t, stop_after_step, 0, "for tests: exit as if killed after this agent step");

namespace {

using carnet::rl::Json;

absl::StatusOr<Json> ReadJson(const std::string& path) {
  ASSIGN_OR_RETURN(const std::string text, carnet::ReadFile(path));
  Json j = Json::parse(text, nullptr, false);
  if (j.is_discarded()) return absl::InvalidArgumentError(absl::StrCat(path, ": not valid JSON"));
  return j;
}

absl::Status Run(const std::atomic<bool>* stop) {
  Json document = Json::object();
  const std::string config_path = carnet::FromCallerDirectory(absl::GetFlag(FLAGS_config));
  if (!config_path.empty()) {
    ASSIGN_OR_RETURN(document, ReadJson(config_path));
  }
  if (const std::string seed = absl::GetFlag(FLAGS_seed); !seed.empty()) {
    uint64_t value = 0;
    if (!absl::SimpleAtoi(seed, &value)) return absl::InvalidArgumentError(absl::StrCat("--seed: \"", seed, "\" is not a uint64"));
    document["seed"] = value;
  }
  ASSIGN_OR_RETURN(carnet::rl::DqnTrainingConfig config,
                   carnet::rl::ParseDqnTrainingConfig(document, config_path.empty() ? "defaults" : config_path));
  const std::string out = carnet::FromCallerDirectory(absl::GetFlag(FLAGS_out));

  std::string backbone_name = absl::GetFlag(FLAGS_backbone);
  std::string architecture = absl::GetFlag(FLAGS_architecture);
  carnet::TensorDict weights;
  carnet::rl::BackboneOptions backbone_options;
  Json source;
  const std::string run_dir = carnet::FromCallerDirectory(absl::GetFlag(FLAGS_run_dir));
  const std::string weights_path = carnet::FromCallerDirectory(absl::GetFlag(FLAGS_weights));
  if (run_dir.empty() == weights_path.empty()) return absl::InvalidArgumentError("give one of --run_dir, --weights");
  if (!run_dir.empty()) {
    const std::string stage = absl::GetFlag(FLAGS_stage);
    ASSIGN_OR_RETURN(carnet::rl::RunBackbone found, carnet::rl::LoadRunBackbone(run_dir, stage));
    if (backbone_name.empty()) backbone_name = carnet::rl::BackboneKindName(found.kind);
    if (architecture.empty()) architecture = found.architecture;
    backbone_options = found.options;
    weights = std::move(found.weights);
    source = {{"run_dir", run_dir}, {"stage", stage}};
  } else {
    ASSIGN_OR_RETURN(weights, carnet::LoadTensorDict(weights_path));
    source = {{"weights", weights_path}};
  }
  if (backbone_name.empty()) return absl::InvalidArgumentError("--backbone: required with --weights");
  if (architecture.empty()) return absl::InvalidArgumentError("--architecture: required (the run's spec names none)");
  ASSIGN_OR_RETURN(const carnet::rl::BackboneKind kind, carnet::rl::ParseBackboneKind(backbone_name));
  ASSIGN_OR_RETURN(const carnet::models::Architecture arch, carnet::models::LoadArchitecture(architecture));
  const std::string origin = run_dir.empty() ? weights_path : run_dir;
  ASSIGN_OR_RETURN(auto backbone, carnet::rl::DrivingBackbone::Create(kind, arch, weights, origin, backbone_options));
  source["kind"] = backbone_name;
  source["architecture"] = architecture;
  source["weights_hash"] = carnet::rl::TensorsHash(backbone->StateTensors());

  carnet::rl::DqnTrainingOptions options;
  options.out_dir = out;
  options.backbone_source = source;
  options.stop_after_step = absl::GetFlag(FLAGS_stop_after_step);
  options.stop = stop;
  ASSIGN_OR_RETURN(const carnet::rl::DqnTrainingOutcome outcome, carnet::rl::TrainDqn(config, *backbone, options));
  const Json& r = outcome.result;
  Json line = {{"out", out},
               {"already_finished", outcome.already_finished},
               {"backbone", r.at("backbone_kind")},
               {"steps", r.at("steps")},
               {"mean_eval_reward", r.at("mean_eval_reward")},
               {"terms", r.at("final_eval").at("mean_terms")},
               {"mean_length", r.at("final_eval").at("mean_length")},
               {"mean_route_completion", r.at("final_eval").at("mean_route_completion")}};
  if (!outcome.speed.is_null()) {
    line["agent_steps_per_s"] = outcome.speed.at("agent_steps_per_s");
    line["seconds"] = outcome.speed.at("seconds");
  }
  std::printf("%s\n", line.dump().c_str());
  return absl::OkStatus();
}

}  // namespace

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);
  carnet::ExitOnFlagErrors("train_dqn",
                           {carnet::FlagNonEmpty("out", absl::GetFlag(FLAGS_out)),
                            carnet::FlagAtLeast("stop_after_step", absl::GetFlag(FLAGS_stop_after_step), 0)});
  const std::atomic<bool>* stop = carnet::StopOnSigterm();
  const absl::Status status = Run(stop);
  if (!status.ok()) {
    std::fprintf(stderr, "train_dqn: %s\n", status.ToString().c_str());
    return stop->load() && absl::IsCancelled(status) ? carnet::kStoppedExitStatus : 1;
  }
  return 0;
}
