// Records autopilot driving into a dataset (envs/recorder.h).
//   bazel run //envs:record -- --town=town01 --steps=300000 --out=/data/sim --seed=1
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/strings/str_split.h"
#include "core/flag_checks.h"
#include "envs/recorder.h"
#include "core/user_path.h"

ABSL_FLAG(std::string, town, "town01", "town spec (envs/towns/<name>.json or a path)");
ABSL_FLAG(std::string, appearance, "default", "appearance spec (envs/appearances/<name>.json or a path)");
ABSL_FLAG(int64_t, steps, 1000, "time steps to record in total");
ABSL_FLAG(std::string, out, "", "dataset directory");
ABSL_FLAG(uint64_t, seed, 1, "run seed: routes, traffic, lights, camera noise");
ABSL_FLAG(uint64_t, layout_seed, 0, "town layout seed (buildings, trees)");
ABSL_FLAG(std::string, cameras, "front,left,right,rear", "comma-separated cameras");
ABSL_FLAG(int, size, 256, "image width and height");
ABSL_FLAG(bool, rgb, false, "also store RGB frames");
ABSL_FLAG(bool, segmentation, true, "also store segmentation class ids");
ABSL_FLAG(int, max_episode_steps, 1000, "episode step limit");
ABSL_FLAG(bool, overwrite, false, "replace an existing dataset in --out");

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);
  carnet::ExitOnFlagErrors("record", {carnet::FlagNonEmpty("out", absl::GetFlag(FLAGS_out)), carnet::FlagNonEmpty("town", absl::GetFlag(FLAGS_town)),
                               carnet::FlagNonEmpty("appearance", absl::GetFlag(FLAGS_appearance)),
                               carnet::FlagNonEmpty("cameras", absl::GetFlag(FLAGS_cameras)),
                               carnet::FlagAtLeast("steps", absl::GetFlag(FLAGS_steps), 1),
                               carnet::FlagInRange("size", absl::GetFlag(FLAGS_size), 16, 4096),
                               carnet::FlagAtLeast("max_episode_steps", absl::GetFlag(FLAGS_max_episode_steps), 1)});
  carnet::envs::RecordOptions options;
  options.env.town = absl::GetFlag(FLAGS_town);
  options.env.appearance = absl::GetFlag(FLAGS_appearance);
  options.env.layout_seed = absl::GetFlag(FLAGS_layout_seed);
  options.env.cameras = absl::StrSplit(absl::GetFlag(FLAGS_cameras), ',');
  options.env.width = options.env.height = absl::GetFlag(FLAGS_size);
  options.env.rgb = absl::GetFlag(FLAGS_rgb);
  options.env.segmentation = absl::GetFlag(FLAGS_segmentation);
  options.env.max_steps = absl::GetFlag(FLAGS_max_episode_steps);
  options.steps = absl::GetFlag(FLAGS_steps);
  options.out = carnet::FromCallerDirectory(absl::GetFlag(FLAGS_out));
  options.seed = absl::GetFlag(FLAGS_seed);
  options.overwrite = absl::GetFlag(FLAGS_overwrite);
  const auto summary = carnet::envs::RecordDataset(options);
  if (!summary.ok()) {
    std::fprintf(stderr, "record: %s\n", summary.status().ToString().c_str());
    return 1;
  }
  std::printf("recorded %ld steps in %d episodes to %s\n", static_cast<long>(summary->steps), summary->episodes,
              options.out.c_str());
  for (const auto& [reason, n] : summary->endings) std::printf("  %s: %d\n", reason.c_str(), n);
  return 0;
}
