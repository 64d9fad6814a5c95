// Open-loop "dream" rollouts: from a start window, a world model predicts
// the next latent from its own previous predictions for N steps, and the
// predicted latents are decoded. People compare world models by looking at
// these strips (//baselines/world_models:dream writes them).
//   World Models: the window's VAE means drive the MDN-RNN; each next z is
//     drawn from the mixture (temperature tau; tau = 0 takes the most likely
//     component's mean) and fed back with the carried LSTM state.
//   CARNet: the recurrent net runs over the window's latents (h0 = latent of
//     frame 0, SPEC 1.3), then over its own predictions appended one by one.
// Both run in eval mode without gradients; they take the module itself (`*model`).
#ifndef CARNET_BASELINES_WORLD_MODELS_DREAM_H_
#define CARNET_BASELINES_WORLD_MODELS_DREAM_H_

#include <vector>

#include <ATen/core/Generator.h>
#include <ATen/core/Tensor.h>
#include <opencv2/core.hpp>

#include "absl/status/statusor.h"
#include "baselines/world_models/world_model.h"
#include "models/carnet.h"

namespace carnet::world_models {

struct DreamOptions {
  int steps = 16;            // dreamed frames after the window
  double temperature = 1.0;  // World Models' sampling temperature (>= 0)
  // For action-conditioned models: the action held during the window and the
  // dream (its one-hot is the conditioning). -1: the model must be unconditioned.
  int action = -1;
};

struct Dream {
  at::Tensor latents;  // (steps, L)
  at::Tensor frames;   // (steps, 1, H, W), decoded latents
};

// `window` (T, 1, H, W) in [0, 1], T >= 1. Draws come from `generator`.
absl::StatusOr<Dream> DreamWorldModel(WorldModelImpl& model, const at::Tensor& window, const DreamOptions& options,
                                      at::Generator& generator);

// `window` (T, 1, H, W), T >= 1. Sensor-fused CARNets are refused (their
// state needs a sensor history the dream does not have).
absl::StatusOr<Dream> DreamCarnet(models::CarnetImpl& model, const at::Tensor& window, const DreamOptions& options);

// (N, 1, H, W) images in [0, 1] -> N 8-bit grayscale images (clamped).
std::vector<cv::Mat> ToGrayImages(const at::Tensor& frames);

}  // namespace carnet::world_models

#endif  // CARNET_BASELINES_WORLD_MODELS_DREAM_H_
