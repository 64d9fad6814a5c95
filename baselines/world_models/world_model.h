// The whole World Models baseline (SPEC 1.5) as one module with three
// submodules, trained one after another with the earlier ones frozen:
//   vae         VAE over single frames (models::Autoencoder + mu/log-sigma heads)
//   mdn_rnn     MDN-RNN over the frozen VAE's latents: z_t (+ c_t) -> p(z_{t+1})
//   controller  models::ImitationHead over [z_t, h_{t+1}] of the last seen frame t (L + 256 wide), SPEC 1.4's widths
// Parameter names (checkpoint keys) are "vae.*", "mdn_rnn.*", "controller.*".
//
// The per-batch functions below are what a training stage calls (the
// training engine owns the loop, optimiser and schedule). Each checks that
// the stages before it are frozen (freeze.h) and fails otherwise, so a
// frozen stage cannot silently train. They take the module itself
// (`*world_model`), as a training stage holds it.
#ifndef CARNET_BASELINES_WORLD_MODELS_WORLD_MODEL_H_
#define CARNET_BASELINES_WORLD_MODELS_WORLD_MODEL_H_

#include <cstdint>
#include <string>
#include <vector>

#include <ATen/core/Generator.h>
#include <ATen/core/Tensor.h>
#include <torch/nn/module.h>
#include <torch/nn/pimpl.h>

#include "absl/status/statusor.h"
#include "baselines/world_models/mdn_rnn.h"
#include "baselines/world_models/vae.h"
#include "models/architecture.h"
#include "models/controller.h"

namespace carnet::world_models {

struct WorldModelOptions {
  // Width of c_t appended to z_t in the MDN-RNN: 0 (none), 9 (previous-action
  // one-hot, as WM is conditioned for RL, SPEC 4) or a sensor count.
  int conditioning = 0;
  int rnn_hidden = 256;
  int gaussians = 5;
  // CARNet's controller MLP (SPEC 1.4: 128 > 128 > 64 > 9, logits), on the
  // wider input [z_t, h_t].
  models::ControllerOptions controller;
};

class WorldModelImpl : public torch::nn::Module {
 public:
  WorldModelImpl(models::Architecture arch, WorldModelOptions options = {});

  Vae& vae() { return vae_; }
  MdnRnn& mdn_rnn() { return mdn_rnn_; }
  models::ImitationHead& controller() { return controller_; }
  const WorldModelOptions& options() const { return options_; }
  int latent_dim() const { return vae_->latent_dim(); }
  // Controller input width: L + rnn_hidden (384 for latent 128).
  int feature_dim() const { return latent_dim() + options_.rnn_hidden; }

 private:
  WorldModelOptions options_;
  Vae vae_{nullptr};
  MdnRnn mdn_rnn_{nullptr};
  models::ImitationHead controller_{nullptr};
};
TORCH_MODULE(WorldModel);

// Parameter counts of the baseline's parts for the parameter table
// (//tools:param_count): "<prefix>.vae", "<prefix>.mdn_rnn",
// "<prefix>.controller" and "<prefix>" (the whole model), in that order.
struct ParamRow {
  std::string name;
  int64_t parameters = 0;
};
std::vector<ParamRow> WorldModelsParamRows(const models::Architecture& arch, const WorldModelOptions& options,
                                           const std::string& prefix);

enum class WorldModelStage { kVae, kMdnRnn, kController };

// Name prefixes of the submodules a stage does not train (the earlier
// stages, which must be frozen, and the later ones, which it leaves alone):
// kVae {"mdn_rnn.", "controller."}, kMdnRnn {"vae.", "controller."},
// kController {"vae.", "mdn_rnn."}. For FreezePrefixes or a training
// stage's frozen_prefixes().
std::vector<std::string> FrozenPrefixes(WorldModelStage stage);

// Gets `model` ready to train `stage`: the stage's own submodule trainable
// and in train mode, FrozenPrefixes(stage) frozen.
void PrepareStage(WorldModelImpl& model, WorldModelStage stage);

// Stage 2's targets: z ~ q(z | x) of the (frozen) VAE for every frame of
// `frames` (B, T, 1, H, W), drawn with `generator` even though the VAE is in
// eval mode (SPEC: "target z sampled from the frozen VAE"). (B, T, L), no grad.
absl::StatusOr<at::Tensor> SampleLatents(WorldModelImpl& model, const at::Tensor& frames, at::Generator& generator);

// Stage 2's loss on a batch of windows: latents z_0..z_{T-1} from
// SampleLatents, MDN-RNN inputs [z_t, c_t] for t = 0..T-2 with
// `conditioning` (B, T-1, C) (undefined when C = 0), and the mean over
// B*(T-1) of -log p(z_{t+1}). Fails unless the VAE is frozen.
absl::StatusOr<at::Tensor> MdnRnnBatchLoss(WorldModelImpl& model, const at::Tensor& frames,
                                           const at::Tensor& conditioning, at::Generator& generator);

// The controller's input for a window (B, T, 1, H, W) of which the first
// T-1 frames are seen and the last is the label's (imitation: the action
// of frame T-1 from the four frames before it): [z_{T-2}, h] with z = the
// VAE mean (deterministic) and h the MDN-RNN hidden state after consuming
// [z_t, c_t] for t = 0..T-2, the state that predicts z_{T-1}: the paper's
// [z_t, h_{t+1}] (Sec. IV-B) on the same four images CARNet's controller
// sees (l(3|2), l(4|3) from frames 0..3, models/controller.h). The last
// frame never enters: with it, WM would classify the labelled frame's
// action from that frame itself while CARNet forecasts it. (B, L +
// rnn_hidden). Fails unless the VAE and the MDN-RNN are frozen.
absl::StatusOr<at::Tensor> ControllerFeatures(WorldModelImpl& model, const at::Tensor& frames,
                                              const at::Tensor& conditioning);
// The same from the frames' VAE means z (B, T, L), computed already (RL
// encodes each frame once, though it sits in T windows).
absl::StatusOr<at::Tensor> ControllerFeaturesFromLatents(WorldModelImpl& model, const at::Tensor& z,
                                                         const at::Tensor& conditioning);

// Which part of ControllerFeatures' [z, h] a controller reads: both (the
// paper), or, as a probe, one with the other set to zero (the head keeps
// its width: a zero input adds nothing to a linear layer's output or to
// its weights' gradient).
enum class ControllerInput { kZH, kZ, kH };
// `features` (B, latent_dim + rnn_hidden) with the part `keep` drops zeroed.
at::Tensor KeepControllerInput(const at::Tensor& features, int64_t latent_dim, ControllerInput keep);

struct ControllerBatch {
  at::Tensor loss;    // cross-entropy, mean over the batch (class-weighted if weights given)
  at::Tensor logits;  // (B, classes)
  int64_t correct = 0;
};

// Stage 3's loss: controller logits from ControllerFeatures, cross-entropy
// against `labels` (B) int64; `class_weights` (classes) optional (SPEC 1.4
// eq. 6 option; undefined = none, the reference code's default).
absl::StatusOr<ControllerBatch> ControllerBatchLoss(WorldModelImpl& model, const at::Tensor& frames,
                                                    const at::Tensor& conditioning, const at::Tensor& labels,
                                                    const at::Tensor& class_weights = {});

}  // namespace carnet::world_models

#endif  // CARNET_BASELINES_WORLD_MODELS_WORLD_MODEL_H_
