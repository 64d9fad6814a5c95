// The driving agent's step rate on CPU, by part: simulator step (physics +
// rendering), observation pipeline (window + frozen backbone forward) and
// agent (epsilon-greedy act, replay insert, one learner update per step
// after --learning_starts), on a randomly initialised backbone (the cost
// does not depend on the weights). The backbone runs with models/fast_layers.h
// on, as //train:run runs a DQN stage (before 2026-12-17's session 11 this
// benchmark left them off, LibTorch's own layers).
//   bazel run -c opt //benchmarks:dqn_driving -- --backbone=carnet --steps=300
// Prints one JSON line: agent steps/s overall and seconds per step of each
// part, measured in process CPU time (wall time on this shared machine
// mostly measures the other tenants) and wall time.
#include <time.h>
#include <torch/types.h>

#include <chrono>
#include <cstdio>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "baselines/world_models/world_model.h"
#include "core/cpu_isa.h"
#include "core/flag_checks.h"
#include "core/process_memory.h"
#include "core/pt_file.h"
#include "core/torch_runtime.h"
#include "data/action_classes.h"
#include "data/model_input.h"
#include "envs/driving_env.h"
#include "envs/vehicle.h"
#include "models/architecture.h"
#include "models/carnet.h"
#include "models/fast_layers.h"
#include "models/state_dict.h"
#include "nlohmann/json.hpp"
#include "rl/dqn_agent.h"
#include "rl/driving_backbone.h"
#include "rl/observation_pipeline.h"

ABSL_FLAG(std::string, backbone, "carnet", "carnet or world_models");
ABSL_FLAG(std::string, architecture, "ae_64_128", "autoencoder architecture (its input size is the frame size)");
ABSL_FLAG(int, steps, 300, "agent steps");
ABSL_FLAG(int, learning_starts, 100, "steps before learner updates begin");
ABSL_FLAG(int, threads, 1, "torch intra-op threads");
ABSL_FLAG(bool, fast_layers, true,
          "models/fast_layers.h: true = all on (as //train:run runs a DQN stage's backbone), or the subset "
          "CARNET_FAST_LAYERS names if set; false = none");
ABSL_FLAG(std::string, save_weights, "",
          "also write the random backbone's state dict here (to try //rl:train_dqn --weights=... by hand)");

namespace {

double CpuSeconds() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

int Fail(const absl::Status& s) {
  std::fprintf(stderr, "dqn_driving: %s\n", s.ToString().c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);
  carnet::ExitOnFlagErrors("dqn_driving",
                           {carnet::FlagOneOf("backbone", absl::GetFlag(FLAGS_backbone), {"carnet", "world_models"}),
                            carnet::FlagNonEmpty("architecture", absl::GetFlag(FLAGS_architecture)),
                            carnet::FlagAtLeast("steps", absl::GetFlag(FLAGS_steps), 1),
                            carnet::FlagAtLeast("learning_starts", absl::GetFlag(FLAGS_learning_starts), 0),
                            carnet::FlagInRange("threads", absl::GetFlag(FLAGS_threads), 1, 256)});
  namespace rl = carnet::rl;
  carnet::models::ApplyFastLayersFlag(absl::GetFlag(FLAGS_fast_layers));
  carnet::SetTorchThreads(absl::GetFlag(FLAGS_threads));
  carnet::SeedTorch(1);
  auto arch = carnet::models::LoadArchitecture(absl::GetFlag(FLAGS_architecture));
  if (!arch.ok()) return Fail(arch.status());
  auto kind = rl::ParseBackboneKind(absl::GetFlag(FLAGS_backbone));
  if (!kind.ok()) return Fail(kind.status());
  carnet::TensorDict weights;
  if (*kind == rl::BackboneKind::kCarnet) {
    carnet::models::CarnetOptions options;
    options.num_sensors = carnet::data::kNumModelSensors;
    weights = carnet::models::ModuleStateDict(*carnet::models::Carnet(*arch, options));
  } else {
    carnet::world_models::WorldModelOptions options;
    options.conditioning = carnet::data::kNumActionClasses;
    weights = carnet::models::ModuleStateDict(*carnet::world_models::WorldModel(*arch, options));
  }
  if (const std::string path = absl::GetFlag(FLAGS_save_weights); !path.empty()) {
    if (absl::Status s = carnet::SaveTensorDict(path, weights); !s.ok()) return Fail(s);
  }
  auto backbone = rl::DrivingBackbone::Create(*kind, *arch, weights, "random");
  if (!backbone.ok()) return Fail(backbone.status());
  carnet::envs::EnvConfig env_config;
  env_config.width = env_config.height = arch->input_size;
  auto env = carnet::envs::DrivingEnv::Create(env_config);
  if (!env.ok()) return Fail(env.status());
  auto pipeline = rl::ObservationPipeline::Create(**env, backbone->get(), rl::FrameWindowConfig());
  if (!pipeline.ok()) return Fail(pipeline.status());
  rl::DqnConfig config;  // SPEC 4: batch 64, replay 5,000, lr 5e-3
  config.learning_starts = absl::GetFlag(FLAGS_learning_starts);
  config.replay.storage = rl::ObsStorage::kFloat16;
  const int64_t dim = (*backbone)->feature_dim();
  auto agent = rl::DqnAgent::Create(config, rl::MakeIdentityExtractor(dim), {dim}, 1);
  if (!agent.ok()) return Fail(agent.status());

  double env_cpu = 0, pipeline_cpu = 0, agent_cpu = 0, reset_cpu = 0;  // reset_cpu: part of env_cpu
  const int steps = absl::GetFlag(FLAGS_steps);
  int episodes = 0;
  const auto wall_start = std::chrono::steady_clock::now();
  const double cpu_start = CpuSeconds();
  auto obs = (*env)->Reset(1);
  if (!obs.ok()) return Fail(obs.status());
  if (absl::Status s = (*pipeline)->Reset(*obs); !s.ok()) return Fail(s);
  auto features = (*pipeline)->Features();
  if (!features.ok()) return Fail(features.status());
  for (int i = 0; i < steps; ++i) {
    double t0 = CpuSeconds();
    const int64_t action = (*agent)->Act(*features);
    double t1 = CpuSeconds();
    auto step = (*env)->Step(carnet::envs::ActionToControls(static_cast<int>(action)));
    if (!step.ok()) return Fail(step.status());
    double t2 = CpuSeconds();
    if (absl::Status s = (*pipeline)->Push(static_cast<int>(action), step->observation); !s.ok()) return Fail(s);
    auto next = (*pipeline)->Features();
    if (!next.ok()) return Fail(next.status());
    double t3 = CpuSeconds();
    const bool terminal = step->done && step->info.done_reason != "step_limit";
    if (absl::Status s = (*agent)->Observe(*features, action, step->reward, *next, terminal, step->done); !s.ok()) {
      return Fail(s);
    }
    double t4 = CpuSeconds();
    env_cpu += t2 - t1;
    pipeline_cpu += t3 - t2;
    agent_cpu += (t1 - t0) + (t4 - t3);
    features = std::move(next);
    if (step->done) {
      ++episodes;
      const double r0 = CpuSeconds();
      obs = (*env)->Reset(1 + episodes);
      if (!obs.ok()) return Fail(obs.status());
      const double r1 = CpuSeconds();
      if (absl::Status s = (*pipeline)->Reset(*obs); !s.ok()) return Fail(s);
      features = (*pipeline)->Features();
      if (!features.ok()) return Fail(features.status());
      env_cpu += r1 - r0;
      reset_cpu += r1 - r0;
      pipeline_cpu += CpuSeconds() - r1;
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const double cpu = CpuSeconds() - cpu_start;
  nlohmann::json out;
  out["benchmark"] = "dqn_driving";
  out["peak_rss_mib"] = carnet::PeakRssMiB();
  out["blas"] = carnet::BlasLibrary();
  out["backbone"] = absl::GetFlag(FLAGS_backbone);
  out["architecture"] = absl::GetFlag(FLAGS_architecture);
  out["frame_size"] = arch->input_size;
  out["feature_dim"] = dim;
  out["steps"] = steps;
  out["learning_starts"] = config.learning_starts;
  out["updates"] = (*agent)->updates();
  out["episodes"] = episodes;
  out["fast_layers"] = carnet::models::FastLayersEnabled();
  out["kernel_variant"] = carnet::KernelVariantName(carnet::BestKernelVariant());
  out["seconds"] = wall;
  out["cpu_seconds"] = cpu;
  out["agent_steps_per_s"] = steps / wall;
  out["agent_steps_per_cpu_s"] = steps / cpu;
  out["env_cpu_ms_per_step"] = 1e3 * env_cpu / steps;
  out["env_reset_cpu_ms_per_episode"] = episodes > 0 ? 1e3 * reset_cpu / episodes : 0.0;
  out["pipeline_cpu_ms_per_step"] = 1e3 * pipeline_cpu / steps;
  out["agent_cpu_ms_per_step"] = 1e3 * agent_cpu / steps;
  out["replay_mib"] = (*agent)->replay().MemoryBytes() / (1024.0 * 1024.0);
  out["threads"] = absl::GetFlag(FLAGS_threads);
  std::printf("%s\n", out.dump().c_str());
  return 0;
}
