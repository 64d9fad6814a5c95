// Records autopilot driving into a dataset (data/dataset_writer.h), one log
// per episode (random start and goal), streaming: memory does not grow with
// --steps.
//   bazel run //envs:record -- --town=town01 --steps=300000 --out=/data/carla_like --seed=1
//
// Each step stores the frames the car saw and the sensor row of that moment;
// its "throttle", "steer", "brake" are the controls the autopilot then
// applied (equal to "desired_*"), so (frame_t, controls_t) pairs are what an
// imitation learner needs.
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "core/progress.h"
#include "core/seeding.h"
#include "core/status_macros.h"
#include "data/dataset_writer.h"
#include "envs/driving_env.h"
#include "nlohmann/json.hpp"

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

namespace carnet::envs {
namespace {

absl::Status Record() {
  const std::string out = absl::GetFlag(FLAGS_out);
  if (out.empty()) return absl::InvalidArgumentError("--out: a dataset directory is required");
  const int64_t total = absl::GetFlag(FLAGS_steps);
  if (total <= 0) return absl::InvalidArgumentError(absl::StrCat("--steps: must be positive, got ", total));
  EnvConfig config;
  config.town = absl::GetFlag(FLAGS_town);
  config.appearance = absl::GetFlag(FLAGS_appearance);
  config.layout_seed = absl::GetFlag(FLAGS_layout_seed);
  config.cameras = absl::StrSplit(absl::GetFlag(FLAGS_cameras), ',');
  config.width = config.height = absl::GetFlag(FLAGS_size);
  config.rgb = absl::GetFlag(FLAGS_rgb);
  config.segmentation = absl::GetFlag(FLAGS_segmentation);
  config.max_steps = absl::GetFlag(FLAGS_max_episode_steps);
  ASSIGN_OR_RETURN(std::unique_ptr<DrivingEnv> env, DrivingEnv::Create(config));

  data::DatasetSchema schema;
  schema.width = config.width;
  schema.height = config.height;
  schema.cameras = config.cameras;
  schema.rgb = config.rgb;
  schema.segmentation = config.segmentation;
  schema.sensors = env->sensor_names();
  const uint64_t seed = absl::GetFlag(FLAGS_seed);
  data::Provenance provenance;
  provenance.source = "simulator";
  provenance.seed = seed;
  nlohmann::json details = {{"simulator", "carnet envs (MuJoCo)"},
                            {"town", config.town},
                            {"appearance", config.appearance},
                            {"layout_seed", config.layout_seed},
                            {"control_dt", config.control_dt},
                            {"physics_dt", config.physics_dt},
                            {"max_episode_steps", config.max_steps},
                            {"driver", "autopilot"},
                            {"controls", "throttle/steer/brake = the autopilot's controls applied at that step"}};
  provenance.details_json = details.dump();
  data::WriterOptions options;
  options.overwrite = absl::GetFlag(FLAGS_overwrite);
  ASSIGN_OR_RETURN(std::unique_ptr<data::DatasetWriter> writer,
                   data::DatasetWriter::Create(out, schema, provenance, options));

  const int throttle = 0, steer = 1, brake = 2;  // canonical first columns
  SeedTree seeds(seed);
  Progress progress("record", total, "steps");
  int64_t done = 0;
  int episode = 0;
  std::map<std::string, int> endings;
  while (done < total) {
    ASSIGN_OR_RETURN(Observation obs, env->Reset(seeds.Seed(absl::StrCat("episode_", episode))));
    RETURN_IF_ERROR(writer->BeginLog(absl::StrFormat("episode_%05d", episode)));
    bool episode_done = false;
    while (!episode_done && done < total) {
      const Controls c = env->AutopilotControls();
      data::StepFrames frames;
      for (size_t k = 0; k < config.cameras.size(); ++k) {
        frames.gray.push_back(obs.gray[k].data());
        if (config.rgb) frames.rgb.push_back(obs.rgb[k].data());
        if (config.segmentation) frames.seg.push_back(obs.seg[k].data());
      }
      frames.sensors = obs.sensors;
      frames.sensors[throttle] = static_cast<float>(c.throttle);
      frames.sensors[steer] = static_cast<float>(c.steer);
      frames.sensors[brake] = static_cast<float>(c.brake);
      RETURN_IF_ERROR(writer->AddStep(frames));
      ++done;
      ASSIGN_OR_RETURN(StepResult r, env->Step(c));
      obs = std::move(r.observation);
      if (r.done) {
        episode_done = true;
        ++endings[r.info.done_reason];
      }
      if (done % 50 == 0 || done == total) {
        std::string tail = absl::StrCat("episode ", episode);
        for (const auto& [reason, n] : endings) absl::StrAppend(&tail, ", ", reason, " ", n);
        progress.Update(done, tail);
      }
    }
    RETURN_IF_ERROR(writer->EndLog());
    ++episode;
  }
  RETURN_IF_ERROR(writer->Finish());
  std::string summary = absl::StrCat(episode, " episodes");
  for (const auto& [reason, n] : endings) absl::StrAppend(&summary, ", ", reason, " ", n);
  progress.Finish(summary);
  std::printf("recorded %ld steps in %d episodes to %s\n", static_cast<long>(done), episode, out.c_str());
  return absl::OkStatus();
}

}  // namespace
}  // namespace carnet::envs

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);
  const absl::Status s = carnet::envs::Record();
  if (!s.ok()) {
    std::fprintf(stderr, "record: %s\n", s.ToString().c_str());
    return 1;
  }
  return 0;
}
