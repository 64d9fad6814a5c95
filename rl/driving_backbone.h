// The frozen backbones under the DQN head in the driving task (SPEC 4),
// built from the weights a finished training run left behind:
//   CARNet        encoder + GRU with sensor fusion (data::kNumModelSensors), the
//                 head's input [l(T-2|T-3), l(T-1|T-2)] exactly as
//                 models::ImitationController::Features (2L wide);
//   World Models  VAE + MDN-RNN conditioned on the previous actions'
//                 one-hots (conditioning = data::kNumActionClasses), the head's input [z_{T-2},
//                 h after it] exactly as world_models::ControllerFeatures.
// Both read the window's first T-1 frames, the same ones: the window ends at
// the current step, whose frame neither head sees (as in imitation, where
// the last frame is the label's).
// Both are frozen (no parameter requires grad, eval mode) and run without
// autograd, so nothing in them ever changes.
#ifndef CARNET_RL_DRIVING_BACKBONE_H_
#define CARNET_RL_DRIVING_BACKBONE_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <ATen/core/Tensor.h>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/pt_file.h"
#include "models/architecture.h"
#include "models/carnet.h"

namespace carnet::rl {

enum class BackboneKind { kCarnet, kWorldModels };
absl::StatusOr<BackboneKind> ParseBackboneKind(absl::string_view name);  // "carnet", "world_models"
std::string BackboneKindName(BackboneKind kind);

// A batch of windows as the backbones take them (SPEC 2.1, oldest first).
struct BackboneWindow {
  at::Tensor frames;   // (B, T, 1, H, W) float32 in [0, 1]
  at::Tensor sensors;  // (B, T, data::kNumModelSensors) float32, data/model_input.h
  at::Tensor actions;  // (B, T-1, data::kNumActionClasses) float32 one-hots of the actions taken at frames 0..T-2 (zeros: none)
  // (B, T, L): the frames' latents (DrivingBackbone::Encode). When defined,
  // Features takes them and `frames` may stay undefined.
  at::Tensor latents;
};

// The model options a training run's spec.json may set ("model": "rnn",
// "wm_rnn_hidden", "wm_gaussians"); the defaults are SPEC 1.3 / 1.5's.
struct BackboneOptions {
  models::RecurrentKind recurrent = models::RecurrentKind::kGru;
  int wm_rnn_hidden = 256;
  int wm_gaussians = 5;
};

class DrivingBackbone {
 public:
  // `weights` is the state dict of a models::Carnet (stage kind
  // carnet_joint), of a models::ImitationController (kind imitation: keys
  // backbone.* and imitation.*) or of a world_models::WorldModel (vae.*,
  // mdn_rnn.*, controller.*). Names, shapes and completeness are checked
  // (errors name `origin`).
  static absl::StatusOr<std::unique_ptr<DrivingBackbone>> Create(BackboneKind kind, const models::Architecture& arch,
                                                                 const TensorDict& weights, const std::string& origin,
                                                                 const BackboneOptions& options = {});
  ~DrivingBackbone();

  BackboneKind kind() const;
  int input_size() const;      // H = W of the frames it takes
  int64_t feature_dim() const;  // width of Features()

  // (B, feature_dim) float32, without autograd.
  absl::StatusOr<at::Tensor> Features(const BackboneWindow& window);
  // The latents Features makes of frames (N, 1, H, W): (N, L), without
  // autograd (CARNet's encoder output, the World Models VAE's mean).
  at::Tensor Encode(const at::Tensor& frames);

  // Every parameter and buffer, to check that nothing changes.
  std::vector<at::Tensor> StateTensors() const;

  // The trained imitation head (imitation.fc.* of an ImitationController,
  // controller.fc.* of a WorldModel) in the DQN head's order (weight, bias
  // per layer), or empty when `weights` had none (a carnet_joint dict).
  const std::vector<at::Tensor>& imitation_head() const;

 private:
  struct Impl;
  explicit DrivingBackbone(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// A content hash of tensors (shapes, dtypes and bytes, XXH64 as hex): equal
// hashes before and after training show the backbone stayed bitwise the same.
std::string TensorsHash(const std::vector<at::Tensor>& tensors);

}  // namespace carnet::rl

#endif  // CARNET_RL_DRIVING_BACKBONE_H_
