// DQN machinery throughput on the chain task (rl/chain_task.h) with the
// driving agent's sizes: 256-wide observations (CARNet's head input, SPEC
// 1.4), 9 actions, the controller-width head, batch 64, replay 5,000.
//   bazel run -c opt //benchmarks:dqn -- --steps=2000
// The first --learning_starts steps only act (epsilon-greedy + replay
// insert); after that every step also runs one learner update (sample,
// forward online/target, backward, Adam, priority update). Prints one JSON
// line: agent steps/s overall and per phase, learner updates/s (over the
// learning phase, acting included), each also per process-CPU second.
#include <time.h>
#include <torch/types.h>

#include <chrono>
#include <cstdio>
#include <thread>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "core/flag_checks.h"
#include "core/process_memory.h"
#include "core/torch_runtime.h"
#include "nlohmann/json.hpp"
#include "rl/chain_task.h"
#include "rl/dqn_agent.h"

ABSL_FLAG(int, steps, 2000, "agent steps in total");
ABSL_FLAG(int, learning_starts, 500, "steps that only act before updates begin");
ABSL_FLAG(int, obs_dim, 256, "observation (feature) width");
ABSL_FLAG(int, threads, 1, "torch intra-op threads");
ABSL_FLAG(std::string, storage, "float16", "replay storage: uint8, float16 or float32");
ABSL_FLAG(uint64_t, seed, 1, "run seed");

namespace {

// Process CPU seconds: on a shared machine wall time mostly measures the
// other tenants, CPU time measures this program.
double CpuSeconds() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

}  // namespace

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);
  carnet::ExitOnFlagErrors(
      "dqn", {carnet::FlagAtLeast("steps", absl::GetFlag(FLAGS_steps), 1),
              carnet::FlagAtLeast("learning_starts", absl::GetFlag(FLAGS_learning_starts), 0),
              carnet::FlagAtLeast("obs_dim", absl::GetFlag(FLAGS_obs_dim), 1),
              carnet::FlagInRange("threads", absl::GetFlag(FLAGS_threads), 1, 256),
              carnet::FlagOneOf("storage", absl::GetFlag(FLAGS_storage), {"uint8", "float16", "float32"})});
  using carnet::rl::ChainTask;
  carnet::SetTorchThreads(absl::GetFlag(FLAGS_threads));
  const int steps = absl::GetFlag(FLAGS_steps);
  const int obs_dim = absl::GetFlag(FLAGS_obs_dim);
  auto storage = carnet::rl::ParseObsStorage(absl::GetFlag(FLAGS_storage));
  if (!storage.ok() || *storage == carnet::rl::ObsStorage::kUint8) {
    std::fprintf(stderr, "dqn: --storage must be float16 or float32 for feature observations\n");
    return 1;
  }
  carnet::rl::DqnConfig config;  // SPEC 4 defaults: 9 actions, lr 5e-3, batch 64, replay 5,000
  config.learning_starts = absl::GetFlag(FLAGS_learning_starts);
  config.replay.storage = *storage;
  auto agent = carnet::rl::DqnAgent::Create(config, carnet::rl::MakeIdentityExtractor(obs_dim), {obs_dim},
                                            absl::GetFlag(FLAGS_seed));
  if (!agent.ok()) {
    std::fprintf(stderr, "dqn: %s\n", agent.status().ToString().c_str());
    return 1;
  }
  carnet::rl::ChainConfig chain;
  chain.obs_dim = obs_dim;
  ChainTask task(chain);
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const double cpu_start = CpuSeconds();
  auto learning_start = start;
  double cpu_learning_start = cpu_start;
  int episodes = 0;
  for (int i = 0; i < steps; ++i) {
    if (i == config.learning_starts) {
      learning_start = Clock::now();
      cpu_learning_start = CpuSeconds();
    }
    const std::vector<float> o = task.Observation();
    const at::Tensor obs = torch::tensor(o);
    const int64_t action = (*agent)->Act(obs);
    const ChainTask::Step step = task.Act(action);
    const at::Tensor next = torch::tensor(task.Observation());
    const absl::Status s = (*agent)->Observe(obs, action, step.reward, next, step.terminal, step.episode_end);
    if (!s.ok()) {
      std::fprintf(stderr, "dqn: %s\n", s.ToString().c_str());
      return 1;
    }
    if (step.episode_end) {
      task.Reset();
      ++episodes;
    }
  }
  const auto end = Clock::now();
  const double cpu_end = CpuSeconds();
  const double total_s = std::chrono::duration<double>(end - start).count();
  const double act_s = std::chrono::duration<double>(learning_start - start).count();
  const double learn_s = std::chrono::duration<double>(end - learning_start).count();
  const int64_t act_steps = std::min<int64_t>(steps, config.learning_starts);
  nlohmann::json out;
  out["benchmark"] = "dqn";
  out["peak_rss_mib"] = carnet::PeakRssMiB();
  out["blas"] = carnet::BlasLibrary();
  out["task"] = "chain";
  out["steps"] = steps;
  out["obs_dim"] = obs_dim;
  out["num_actions"] = config.num_actions;
  out["batch_size"] = config.batch_size;
  out["replay_storage"] = absl::GetFlag(FLAGS_storage);
  out["replay_mib"] = (*agent)->replay().MemoryBytes() / (1024.0 * 1024.0);
  out["head_parameters"] = (*agent)->HeadParameterCount();
  out["episodes"] = episodes;
  out["updates"] = (*agent)->updates();
  out["seconds"] = total_s;
  out["agent_steps_per_s"] = steps / total_s;
  out["acting_only_steps_per_s"] = act_steps > 0 ? act_steps / act_s : 0.0;
  out["learning_steps_per_s"] = steps > act_steps ? (steps - act_steps) / learn_s : 0.0;
  out["learner_updates_per_s"] = (*agent)->updates() > 0 ? (*agent)->updates() / learn_s : 0.0;
  out["cpu_seconds"] = cpu_end - cpu_start;
  out["agent_steps_per_cpu_s"] = steps / (cpu_end - cpu_start);
  out["learner_updates_per_cpu_s"] =
      (*agent)->updates() > 0 ? (*agent)->updates() / (cpu_end - cpu_learning_start) : 0.0;
  out["threads"] = absl::GetFlag(FLAGS_threads);
  out["hardware_threads"] = std::thread::hardware_concurrency();
  std::printf("%s\n", out.dump().c_str());
  return 0;
}
