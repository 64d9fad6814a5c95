// The imitation controller of SPEC 1.4: an MLP 2L > 128 ReLU > 128 ReLU >
// 64 ReLU > A (logits; no ReLU after the last layer, as in the reference
// code) on the concatenation of the last two predicted latents l(T-2|T-3),
// l(T-1|T-2) of a frozen CARNet backbone that always runs in eval mode.
// Names mirror the reference: `backbone.*` and `imitation.fc.{0,2,4,6}`.
#ifndef CARNET_MODELS_CONTROLLER_H_
#define CARNET_MODELS_CONTROLLER_H_

#include <vector>

#include <torch/nn/module.h>
#include <torch/nn/modules/container/sequential.h>
#include <torch/nn/pimpl.h>

#include "models/carnet.h"

namespace carnet::models {

struct ControllerOptions {
  std::vector<int> hidden = {128, 128, 64};
  int num_actions = 9;  // SPEC 4's discrete actions
};

// The MLP alone (input width -> hidden... -> num_actions), child `fc`.
class ImitationHeadImpl : public torch::nn::Module {
 public:
  ImitationHeadImpl(int input_dim, const ControllerOptions& options);
  at::Tensor forward(const at::Tensor& features);

 private:
  torch::nn::Sequential fc_{nullptr};
};
TORCH_MODULE(ImitationHead);

class ImitationControllerImpl : public torch::nn::Module {
 public:
  // Freezes `backbone` (requires_grad false) and puts it in eval mode.
  ImitationControllerImpl(Carnet backbone, ControllerOptions options = {});

  // frames (B, T, 1, H, W) (+ sensors / actions as the backbone needs) ->
  // logits (B, num_actions). The backbone runs without autograd.
  at::Tensor forward(const at::Tensor& frames, const at::Tensor& sensors = {}, const at::Tensor& actions = {});

  // The head's input: [l(T-2|T-3), l(T-1|T-2)], (B, 2L).
  at::Tensor Features(const at::Tensor& frames, const at::Tensor& sensors = {}, const at::Tensor& actions = {});
  // The same from the frames' latents (B, T, L) (Carnet::PredictFromLatents).
  at::Tensor FeaturesFromLatents(const at::Tensor& latents, const at::Tensor& sensors = {},
                                 const at::Tensor& actions = {});
  // A probe, not the paper's controller: the encoder's codes of the two
  // frames the GRU read last, [z(T-3), z(T-2)] (B, 2L), the same frames
  // as Features' without the GRU, so a head on them says what the
  // recurrent predictions add or lose.
  at::Tensor EncoderFeatures(const at::Tensor& frames);

  // Keeps the backbone in eval mode whatever `on` is.
  void train(bool on = true) override;

  Carnet& backbone() { return backbone_; }
  ImitationHead& head() { return imitation_; }

 private:
  Carnet backbone_{nullptr};
  ImitationHead imitation_{nullptr};
};
TORCH_MODULE(ImitationController);

// Mean cross-entropy of logits (B, A) against action classes (B) (int64);
// `class_weights` (A), optional, are the w_k of the paper's eq. 6 (the
// reference code uses none), normalised as torch's weighted mean.
at::Tensor ImitationLoss(const at::Tensor& logits, const at::Tensor& labels, const at::Tensor& class_weights = {});

}  // namespace carnet::models

#endif  // CARNET_MODELS_CONTROLLER_H_
