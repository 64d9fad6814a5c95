#include "envs/recorder.h"

#include <memory>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/progress.h"
#include "core/seeding.h"
#include "core/status_macros.h"
#include "data/dataset_writer.h"
#include "nlohmann/json.hpp"

namespace carnet::envs {

uint64_t EpisodeSeed(uint64_t run_seed, int episode) {
  return DeriveSeed(run_seed, absl::StrCat("episode_", episode));
}

absl::StatusOr<RecordSummary> RecordDataset(const RecordOptions& options) {
  if (options.out.empty()) return absl::InvalidArgumentError("RecordOptions.out: a dataset directory is required");
  if (options.steps <= 0) {
    return absl::InvalidArgumentError(absl::StrCat("RecordOptions.steps: must be positive, got ", options.steps));
  }
  const EnvConfig& config = options.env;
  ASSIGN_OR_RETURN(std::unique_ptr<DrivingEnv> env, DrivingEnv::Create(config));

  data::DatasetSchema schema;
  schema.width = config.width;
  schema.height = config.height;
  schema.cameras = config.cameras;
  schema.rgb = config.rgb;
  schema.segmentation = config.segmentation;
  schema.sensors = env->sensor_names();
  data::Provenance provenance;
  provenance.source = "simulator";
  provenance.seed = options.seed;
  const nlohmann::json details = {
      {"simulator", "carnet envs (MuJoCo)"},
      {"town", config.town},
      {"appearance", config.appearance},
      {"layout_seed", config.layout_seed},
      {"control_dt", config.control_dt},
      {"physics_dt", config.physics_dt},
      {"max_episode_steps", config.max_steps},
      {"driver", "autopilot"},
      {"controls", "throttle/steer/brake = the autopilot's controls applied at that step"}};
  provenance.details_json = details.dump();
  data::WriterOptions writer_options;
  writer_options.overwrite = options.overwrite;
  ASSIGN_OR_RETURN(std::unique_ptr<data::DatasetWriter> writer,
                   data::DatasetWriter::Create(options.out, schema, provenance, writer_options));

  constexpr int kThrottle = 0, kSteer = 1, kBrake = 2;  // the canonical first columns
  std::unique_ptr<Progress> progress;
  if (options.progress) progress = std::make_unique<Progress>("record", options.steps, "steps");
  RecordSummary summary;
  while (summary.steps < options.steps) {
    ASSIGN_OR_RETURN(Observation obs, env->Reset(EpisodeSeed(options.seed, summary.episodes)));
    RETURN_IF_ERROR(writer->BeginLog(absl::StrFormat("episode_%05d", summary.episodes)));
    bool episode_done = false;
    while (!episode_done && summary.steps < options.steps) {
      const Controls c = env->AutopilotControls();
      data::StepFrames frames;
      for (size_t k = 0; k < config.cameras.size(); ++k) {
        frames.gray.push_back(obs.gray[k].data());
        if (config.rgb) frames.rgb.push_back(obs.rgb[k].data());
        if (config.segmentation) frames.seg.push_back(obs.seg[k].data());
      }
      frames.sensors = obs.sensors;
      frames.sensors[kThrottle] = static_cast<float>(c.throttle);
      frames.sensors[kSteer] = static_cast<float>(c.steer);
      frames.sensors[kBrake] = static_cast<float>(c.brake);
      RETURN_IF_ERROR(writer->AddStep(frames));
      ++summary.steps;
      ASSIGN_OR_RETURN(StepResult r, env->Step(c));
      obs = std::move(r.observation);
      if (r.done) {
        episode_done = true;
        ++summary.endings[r.info.done_reason];
      }
      if (progress != nullptr && (summary.steps % 50 == 0 || summary.steps == options.steps)) {
        std::string tail = absl::StrCat("episode ", summary.episodes);
        for (const auto& [reason, n] : summary.endings) absl::StrAppend(&tail, ", ", reason, " ", n);
        progress->Update(summary.steps, tail);
      }
    }
    RETURN_IF_ERROR(writer->EndLog());
    ++summary.episodes;
  }
  RETURN_IF_ERROR(writer->Finish());
  if (progress != nullptr) progress->Finish(absl::StrCat(summary.episodes, " episodes"));
  return summary;
}

}  // namespace carnet::envs
