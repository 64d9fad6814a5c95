// World Models' open-loop "dream" rollout (models/dream.h has the idea,
// the options and CARNet's): the window's VAE means drive the MDN-RNN; each
// next z is drawn from the mixture (temperature tau; tau = 0 takes the most
// likely component's mean) and fed back with the carried LSTM state. Runs in
// eval mode without gradients on the module itself (`*model`).
#ifndef CARNET_BASELINES_WORLD_MODELS_DREAM_H_
#define CARNET_BASELINES_WORLD_MODELS_DREAM_H_

#include <ATen/core/Generator.h>
#include <ATen/core/Tensor.h>

#include "absl/status/statusor.h"
#include "baselines/world_models/world_model.h"
#include "models/dream.h"

namespace carnet::world_models {

using models::Dream;
using models::DreamOptions;

// `window` (T, 1, H, W) in [0, 1], T >= 1. Draws come from `generator`.
absl::StatusOr<Dream> DreamWorldModel(WorldModelImpl& model, const at::Tensor& window, const DreamOptions& options,
                                      at::Generator& generator);

}  // namespace carnet::world_models

#endif  // CARNET_BASELINES_WORLD_MODELS_DREAM_H_
