// CARNet (SPEC 1.3): the autoencoder and a one-layer recurrent net trained
// jointly. A window holds T frames (T = 5 in the paper). All T frames are
// encoded as one batch of B*T images (BN statistics over B*T) and decoded;
// the recurrent net starts from h0 = the state of frame 0, takes the states
// of frames 0..T-2 as inputs, and its T-1 outputs are the predicted states
// l(1|0)..l(T-1|T-2), whose latent part is decoded into predicted images.
// The state is the latent itself (no projection), or with sensor fusion the
// latent concatenated with W_s s (SPEC 1.3 b). Action conditioning appends
// the previous action's one-hot to the recurrent input (not to the state).
//
// Submodule names mirror the reference: `autoencoder`, `rnn` (torch's GRU /
// LSTM, gate order r,z,n / i,f,g,o), plus `sensor_encoder` (W_s) and
// `sensor_head` for sensor fusion.
#ifndef CARNET_MODELS_CARNET_H_
#define CARNET_MODELS_CARNET_H_

#include <torch/nn/module.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/modules/rnn.h>
#include <torch/nn/pimpl.h>

#include "models/architecture.h"
#include "models/autoencoder.h"

namespace carnet::models {

enum class RecurrentKind { kGru, kLstm };

struct CarnetOptions {
  RecurrentKind recurrent = RecurrentKind::kGru;
  // 0: images only. S > 0: sensor fusion with S sensors (SPEC: 4, namely
  // throttle, steer, brake, speed / 23: data/model_input.h), state width L + S.
  int num_sensors = 0;
  // 0: unconditioned. A > 0: the recurrent input at step t also holds the
  // one-hot of the action taken at frame t (A = 9 for the paper's actions).
  int num_actions = 0;
};

struct CarnetOutput {
  at::Tensor latents;       // (B, T, L), encoder outputs
  at::Tensor pred_latents;  // (B, T-1, L), l(t|t-1) for t = 1..T-1
  at::Tensor recon_images;  // (B*T, 1, H, W), frames in window-major order
  at::Tensor pred_images;   // (B, T-1, 1, H, W), decoded pred_latents
  at::Tensor pred_sensors;  // (B, T-1, S) with sensor fusion, else undefined
};

class CarnetImpl : public torch::nn::Module {
 public:
  CarnetImpl(Architecture arch, CarnetOptions options = {});

  // frames (B, T, 1, H, W) in [0, 1]; sensors (B, T, S) iff num_sensors > 0;
  // actions (B, T-1, A) one-hot (float) iff num_actions > 0.
  CarnetOutput forward(const at::Tensor& frames, const at::Tensor& sensors = {}, const at::Tensor& actions = {});

  // forward without decoding any image (recon_images, pred_images stay
  // undefined): what the controller and RL need.
  CarnetOutput PredictLatents(const at::Tensor& frames, const at::Tensor& sensors = {},
                              const at::Tensor& actions = {});
  // PredictLatents from latents (B, T, L) the encoder gave already: RL
  // encodes each frame once, though it sits in T windows.
  CarnetOutput PredictFromLatents(const at::Tensor& latents, const at::Tensor& sensors = {},
                                  const at::Tensor& actions = {});

  // The recurrent step over a whole sequence: states (B, T', D) with
  // h0 = states[:, 0], inputs states[:, 0..T'-1] (+ actions (B, T', A)),
  // outputs (B, T', D), D = L + S.
  at::Tensor Recur(const at::Tensor& states, const at::Tensor& actions = {});

  Autoencoder& autoencoder() { return autoencoder_; }
  const CarnetOptions& options() const { return options_; }
  int latent_dim() const { return autoencoder_->latent_dim(); }
  int state_dim() const { return latent_dim() + options_.num_sensors; }

 private:
  CarnetOptions options_;
  Autoencoder autoencoder_{nullptr};
  torch::nn::GRU gru_{nullptr};
  torch::nn::LSTM lstm_{nullptr};
  torch::nn::Linear sensor_encoder_{nullptr}, sensor_head_{nullptr};
};
TORCH_MODULE(Carnet);

}  // namespace carnet::models

#endif  // CARNET_MODELS_CARNET_H_
