// Open-loop "dream" rollouts: from a start window, a world model predicts
// the next latent from its own previous predictions for N steps, and the
// predicted latents are decoded. People compare world models by looking at
// these strips (//baselines/world_models:dream writes them).
//   CARNet (here): the recurrent net runs over the window's latents (h0 =
//     latent of frame 0, SPEC 1.3), then over its own predictions appended
//     one by one.
//   World Models: baselines/world_models/dream.h, on the same options.
// Both run in eval mode without gradients; they take the module itself (`*model`).
#ifndef CARNET_MODELS_DREAM_H_
#define CARNET_MODELS_DREAM_H_

#include <cstdint>

#include <ATen/core/Tensor.h>

#include "absl/status/statusor.h"
#include "models/carnet.h"

namespace carnet::models {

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

// `window` (T, 1, H, W), T >= 1. Sensor-fused CARNets are refused (their
// state needs a sensor history the dream does not have).
absl::StatusOr<Dream> DreamCarnet(CarnetImpl& model, const at::Tensor& window, const DreamOptions& options);

// For every dream: the window's shape, steps >= 1, and options.action against
// a model conditioned on `actions` actions (0: unconditioned). `what` names
// the caller in errors.
absl::Status CheckDream(const at::Tensor& window, const DreamOptions& options, int64_t actions, const char* what);

// (1, n, actions) copies of the held action's one-hot, like `like`'s
// options; undefined when actions is 0.
at::Tensor HeldAction(int64_t actions, int action, int64_t n, const at::Tensor& like);

}  // namespace carnet::models

#endif  // CARNET_MODELS_DREAM_H_
