// The driving agent's observation, step by step (SPEC 2.1 / 4): the front
// camera's recent frames, resized to the backbone's input and kept with the
// sensor vector (both exactly as training prepares a recorded step,
// data/model_input.h) and the chosen actions in a FrameWindow; the window of 5
// frames 4 steps apart ending at the current step goes through the frozen
// backbone, whose features are the DQN head's input. The features are
// rounded to float16, the replay's storage type, so acting and learning see
// the same values.
#ifndef CARNET_RL_OBSERVATION_PIPELINE_H_
#define CARNET_RL_OBSERVATION_PIPELINE_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <ATen/core/Tensor.h>

#include "absl/status/statusor.h"
#include "envs/driving_env.h"
#include "rl/driving_backbone.h"
#include "rl/frame_window.h"

namespace carnet::rl {

class ObservationPipeline {
 public:
  // `env` fixes the frame size and where the camera and sensors are;
  // `backbone` (shared, not owned) must outlive the pipeline.
  static absl::StatusOr<std::unique_ptr<ObservationPipeline>> Create(const envs::DrivingEnv& env,
                                                                     DrivingBackbone* backbone,
                                                                     const FrameWindowConfig& window,
                                                                     const std::string& camera = "front");

  // The episode's first observation (after Reset).
  absl::Status Reset(const envs::Observation& obs);
  // The action chosen at the current step, then the observation it led to.
  absl::Status Push(int action, const envs::Observation& obs);

  // The current window as the backbone takes it (batch of one), with its
  // frames; Features uses the latents of the same frames instead.
  BackboneWindow Window() const;
  // The head's input for the current window: (feature_dim) float32 holding
  // float16 values.
  absl::StatusOr<at::Tensor> Features();

  const FrameWindow& window() const { return window_; }
  int64_t feature_dim() const { return backbone_->feature_dim(); }
  int camera_index() const { return camera_; }  // in the env's camera list

 private:
  ObservationPipeline(DrivingBackbone* backbone, const FrameWindowConfig& window, int camera, int source_width,
                      int source_height, std::vector<int> sensor_indices);
  // The backbone-sized frame and the backbone's sensor vector of `obs`, and
  // the frame's latent in the current step's slot.
  absl::Status Convert(const envs::Observation& obs);
  void EncodeFrame();
  // The window's sensors and actions (no frames).
  BackboneWindow Conditioning() const;

  DrivingBackbone* backbone_;
  FrameWindow window_;
  int camera_;
  int source_width_, source_height_;
  std::vector<int> sensor_indices_;  // throttle, steer, brake, speed in obs.sensors
  std::vector<uint8_t> frame_;       // input_size^2, the last converted frame
  std::vector<float> sensors_;       // 4, the last converted sensors
  // Per step kept by the window (slot step % span): its frame's latent
  // (1, L). Each frame is encoded once, though it sits in T windows.
  std::vector<at::Tensor> latents_;
};

}  // namespace carnet::rl

#endif  // CARNET_RL_OBSERVATION_PIPELINE_H_
