// Simulator throughput: env steps per second (physics + traffic + sensors +
// rendering + observation) while the autopilot drives, resetting on done.
//   bazel run -c opt //benchmarks:env_step -- --cameras=front --steps=500
//   bazel run -c opt //benchmarks:env_step -- --cameras=all --segmentation
// Prints one JSON line.
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/strings/str_split.h"
#include "core/flag_checks.h"
#include "core/process_memory.h"
#include "envs/driving_env.h"
#include "nlohmann/json.hpp"

ABSL_FLAG(std::string, cameras, "front", "comma-separated cameras, or \"all\"");
ABSL_FLAG(int, steps, 500, "timed steps");
ABSL_FLAG(int, warmup, 20, "untimed steps first");
ABSL_FLAG(int, size, 256, "image width and height");
ABSL_FLAG(bool, segmentation, false, "also render segmentation");
ABSL_FLAG(bool, rgb, false, "also return RGB frames");
ABSL_FLAG(std::string, town, "town01", "town spec");
ABSL_FLAG(std::string, appearance, "default", "appearance spec");
ABSL_FLAG(uint64_t, seed, 1, "episode seed");

namespace {

// CPU seconds used by all threads of this process (llvmpipe renders on
// several): on a busy shared machine this tracks the cost better than wall time.
double ProcessCpuSeconds() {
  rusage u;
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double LoadAverage() {
  double load = -1;
  if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &load) != 1) load = -1;
    std::fclose(f);
  }
  return load;
}

// Runs the autopilot for warmup + steps; returns the timed seconds.
double TimeSteps(carnet::envs::DrivingEnv& env, int warmup, int steps, uint64_t seed, int* episodes,
                 double* cpu_seconds) {
  uint64_t episode_seed = seed;
  if (!env.Reset(episode_seed).ok()) return -1;
  auto start = std::chrono::steady_clock::now();
  double cpu_start = ProcessCpuSeconds();
  for (int i = 0; i < warmup + steps; ++i) {
    if (i == warmup) {
      start = std::chrono::steady_clock::now();
      cpu_start = ProcessCpuSeconds();
    }
    auto r = env.Step(env.AutopilotControls());
    if (!r.ok()) {
      std::fprintf(stderr, "%s\n", std::string(r.status().message()).c_str());
      return -1;
    }
    if (r->done) {
      ++*episodes;
      if (!env.Reset(++episode_seed).ok()) return -1;
    }
  }
  *cpu_seconds = ProcessCpuSeconds() - cpu_start;
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);
  carnet::ExitOnFlagErrors("env_step", {carnet::FlagAtLeast("steps", absl::GetFlag(FLAGS_steps), 1),
                                        carnet::FlagAtLeast("warmup", absl::GetFlag(FLAGS_warmup), 0),
                                        carnet::FlagInRange("size", absl::GetFlag(FLAGS_size), 16, 4096),
                                        carnet::FlagNonEmpty("cameras", absl::GetFlag(FLAGS_cameras)),
                                        carnet::FlagNonEmpty("town", absl::GetFlag(FLAGS_town)),
                                        carnet::FlagNonEmpty("appearance", absl::GetFlag(FLAGS_appearance))});
  carnet::envs::EnvConfig config;
  config.town = absl::GetFlag(FLAGS_town);
  config.appearance = absl::GetFlag(FLAGS_appearance);
  config.width = config.height = absl::GetFlag(FLAGS_size);
  config.segmentation = absl::GetFlag(FLAGS_segmentation);
  config.rgb = absl::GetFlag(FLAGS_rgb);
  const std::string cameras = absl::GetFlag(FLAGS_cameras);
  config.cameras = cameras == "all" ? std::vector<std::string>{"front", "left", "right", "rear"}
                                    : std::vector<std::string>(absl::StrSplit(cameras, ','));
  auto env = carnet::envs::DrivingEnv::Create(config);
  if (!env.ok()) {
    std::fprintf(stderr, "env_step: %s\n", env.status().ToString().c_str());
    return 1;
  }
  const int steps = absl::GetFlag(FLAGS_steps);
  int episodes = 0;
  double cpu = 0, bare_cpu = 0;
  const double load_before = LoadAverage();
  const double seconds = TimeSteps(**env, absl::GetFlag(FLAGS_warmup), steps, absl::GetFlag(FLAGS_seed), &episodes, &cpu);
  if (seconds <= 0) return 1;
  // The same drive without rendering: what physics, traffic and sensors cost.
  config.render = false;
  auto bare = carnet::envs::DrivingEnv::Create(config);
  if (!bare.ok()) return 1;
  int bare_episodes = 0;
  const double bare_seconds = TimeSteps(**bare, absl::GetFlag(FLAGS_warmup), steps, absl::GetFlag(FLAGS_seed), &bare_episodes,
                                     &bare_cpu);
  nlohmann::json out;
  out["benchmark"] = "env_step";
  out["peak_rss_mib"] = carnet::PeakRssMiB();
  out["town"] = config.town;
  out["cameras"] = config.cameras;
  out["width"] = config.width;
  out["height"] = config.height;
  out["segmentation"] = config.segmentation;
  out["rgb"] = config.rgb;
  out["steps"] = steps;
  out["episodes_finished"] = episodes;
  out["seconds"] = seconds;
  out["steps_per_s"] = steps / seconds;
  out["ms_per_step"] = 1000 * seconds / steps;
  out["cpu_ms_per_step"] = 1000 * cpu / steps;
  out["no_render_steps_per_s"] = steps / bare_seconds;
  out["no_render_cpu_ms_per_step"] = 1000 * bare_cpu / steps;
  out["load_average_1m"] = load_before;
  out["hardware_threads"] = std::thread::hardware_concurrency();
  std::printf("%s\n", out.dump().c_str());
  return 0;
}
