#include "rl/observation_pipeline.h"

#include <torch/types.h>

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
      sensors_(data::kNumModelSensors),
      latents_(window_.span()) {}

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

void ObservationPipeline::EncodeFrame() {
  const int size = backbone_->input_size();
  at::Tensor frame = torch::empty({1, 1, size, size});
  data::GrayToUnit(frame_.data(), static_cast<int64_t>(frame_.size()), frame.data_ptr<float>());  // as the loader
  latents_[window_.step() % window_.span()] = backbone_->Encode(frame);
}

absl::Status ObservationPipeline::Reset(const envs::Observation& obs) {
  RETURN_IF_ERROR(Convert(obs));
  window_.Reset(frame_.data(), sensors_);
  EncodeFrame();
  return absl::OkStatus();
}

absl::Status ObservationPipeline::Push(int action, const envs::Observation& obs) {
  RETURN_IF_ERROR(Convert(obs));
  window_.Push(action, frame_.data(), sensors_);
  EncodeFrame();
  return absl::OkStatus();
}

BackboneWindow ObservationPipeline::Conditioning() const {
  const int t = window_.frames();
  BackboneWindow w;
  w.sensors = torch::tensor(window_.Sensors()).view({1, t, data::kNumModelSensors});
  std::vector<float> one_hots(static_cast<size_t>(t - 1) * data::kNumActionClasses, 0.f);
  const std::vector<int> actions = window_.Actions();
  for (int i = 0; i + 1 < t; ++i) {
    if (actions[i] >= 0) one_hots[static_cast<size_t>(i) * data::kNumActionClasses + actions[i]] = 1.f;
  }
  w.actions = torch::tensor(one_hots).view({1, t - 1, data::kNumActionClasses});
  return w;
}

BackboneWindow ObservationPipeline::Window() const {
  const int t = window_.frames();
  const int size = backbone_->input_size();
  std::vector<uint8_t> bytes(static_cast<size_t>(t) * size * size);
  window_.Frames(bytes.data());
  BackboneWindow w = Conditioning();
  w.frames = torch::empty({1, t, 1, size, size});
  data::GrayToUnit(bytes.data(), static_cast<int64_t>(bytes.size()), w.frames.data_ptr<float>());  // as the loader
  return w;
}

absl::StatusOr<at::Tensor> ObservationPipeline::Features() {
  BackboneWindow w = Conditioning();
  std::vector<at::Tensor> latents;
  for (int64_t step : window_.WindowSteps()) latents.push_back(latents_[step % window_.span()]);
  w.latents = torch::stack(latents, 1);  // (1, T, L)
  ASSIGN_OR_RETURN(const at::Tensor features, backbone_->Features(w));
  return features.squeeze(0).to(torch::kHalf).to(torch::kFloat);
}

}  // namespace carnet::rl
