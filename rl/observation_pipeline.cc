#include "rl/observation_pipeline.h"

#include <torch/torch.h>

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "core/status_macros.h"
#include "data/action_classes.h"
#include "data/model_input.h"

namespace carnet::rl {

absl::StatusOr<std::unique_ptr<ObservationPipeline>> ObservationPipeline::Create(const envs::DrivingEnv& env,
                                                                                 DrivingBackbone* backbone,
                                                                                 const FrameWindowConfig& window,
                                                                                 const std::string& camera) {
  const envs::EnvConfig& config = env.config();
  if (!config.render) return absl::InvalidArgumentError("observation pipeline: the env must render (render: true)");
  const auto cam = std::find(config.cameras.begin(), config.cameras.end(), camera);
  if (cam == config.cameras.end()) {
    return absl::InvalidArgumentError(absl::StrCat("observation pipeline: the env has no camera \"", camera, "\""));
  }
  if (window.frames < 3 || window.delta < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("observation pipeline: window of ", window.frames, " frames, delta ", window.delta,
                     " (the backbones need at least 3 frames and delta >= 1)"));
  }
  std::vector<int> indices;
  const std::vector<std::string>& names = env.sensor_names();
  for (const char* name : data::kModelSensorNames) {
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) {
      return absl::InvalidArgumentError(absl::StrCat("observation pipeline: the env has no sensor \"", name, "\""));
    }
    indices.push_back(static_cast<int>(it - names.begin()));
  }
  return std::unique_ptr<ObservationPipeline>(new ObservationPipeline(
      backbone, window, static_cast<int>(cam - config.cameras.begin()), config.width, config.height, indices));
}

ObservationPipeline::ObservationPipeline(DrivingBackbone* backbone, const FrameWindowConfig& window, int camera,
                                         int source_width, int source_height, std::vector<int> sensor_indices)
    : backbone_(backbone),
      window_(window, static_cast<int64_t>(backbone->input_size()) * backbone->input_size(), data::kNumModelSensors),
      camera_(camera),
      source_width_(source_width),
      source_height_(source_height),
      sensor_indices_(std::move(sensor_indices)),
      frame_(static_cast<size_t>(backbone->input_size()) * backbone->input_size()),
      sensors_(data::kNumModelSensors) {}

absl::Status ObservationPipeline::Convert(const envs::Observation& obs) {
  if (camera_ >= static_cast<int>(obs.gray.size()) ||
      obs.gray[camera_].size() != static_cast<size_t>(source_width_) * source_height_) {
    return absl::InvalidArgumentError(absl::StrCat("observation pipeline: camera ", camera_, " frame is not ",
                                                   source_width_, "x", source_height_, " grayscale"));
  }
  float raw[data::kNumModelSensors];
  for (int i = 0; i < data::kNumModelSensors; ++i) {
    const int index = sensor_indices_[i];
    if (index >= static_cast<int>(obs.sensors.size())) {
      return absl::InvalidArgumentError(absl::StrCat("observation pipeline: sensor ", index, " missing"));
    }
    raw[i] = obs.sensors[index];
  }
  // As training prepares a recorded step (data/model_input.h).
  data::ModelSensorRow(raw, sensors_.data());
  const int size = backbone_->input_size();
  data::ResizeGray(obs.gray[camera_].data(), source_width_, source_height_, frame_.data(), size, size);
  return absl::OkStatus();
}

absl::Status ObservationPipeline::Reset(const envs::Observation& obs) {
  RETURN_IF_ERROR(Convert(obs));
  window_.Reset(frame_.data(), sensors_);
  return absl::OkStatus();
}

absl::Status ObservationPipeline::Push(int action, const envs::Observation& obs) {
  RETURN_IF_ERROR(Convert(obs));
  window_.Push(action, frame_.data(), sensors_);
  return absl::OkStatus();
}

BackboneWindow ObservationPipeline::Window() const {
  const int t = window_.frames();
  const int size = backbone_->input_size();
  std::vector<uint8_t> bytes(static_cast<size_t>(t) * size * size);
  window_.Frames(bytes.data());
  BackboneWindow w;
  w.frames = torch::empty({1, t, 1, size, size});
  float* out = w.frames.data_ptr<float>();
  data::GrayToUnit(bytes.data(), static_cast<int64_t>(bytes.size()), out);  // as the loader
  w.sensors = torch::tensor(window_.Sensors()).view({1, t, data::kNumModelSensors});
  w.actions = torch::zeros({1, t - 1, data::kNumActionClasses});
  const std::vector<int> actions = window_.Actions();
  for (int i = 0; i + 1 < t; ++i) {
    if (actions[i] >= 0) w.actions[0][i][actions[i]] = 1.0f;
  }
  return w;
}

absl::StatusOr<at::Tensor> ObservationPipeline::Features() {
  ASSIGN_OR_RETURN(const at::Tensor features, backbone_->Features(Window()));
  return features.squeeze(0).to(torch::kHalf).to(torch::kFloat);
}

}  // namespace carnet::rl
