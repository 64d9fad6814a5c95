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

// What the head reads, (B, 2L) each. kPredictions is the controller of
// SPEC 1.4 (the reference code); the others are probes, not in the paper,
// that say where its accuracy comes from. z(t) is the encoder's code of
// frame t, l(t|t-1) the GRU's prediction of it; the GRU reads frames up to
// T-2 and the label is frame T-1's action.
enum class ControllerInput {
  kPredictions,        // [l(T-2|T-3), l(T-1|T-2)]: the last two GRU outputs
  kCodes,              // [z(T-3), z(T-2)]: the same frames' codes, without the GRU
  kCodeAndPrediction,  // [z(T-2), l(T-1|T-2)]: the paper's text's "previous and predicted"
                       // latents, the form of World Models' [z, h]
};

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

  // The head's input (B, 2L), by default [l(T-2|T-3), l(T-1|T-2)].
  at::Tensor Features(const at::Tensor& frames, const at::Tensor& sensors = {}, const at::Tensor& actions = {},
                      ControllerInput input = ControllerInput::kPredictions);
  // The same from the frames' latents (B, T, L) (Carnet::PredictFromLatents).
  at::Tensor FeaturesFromLatents(const at::Tensor& latents, const at::Tensor& sensors = {},
                                 const at::Tensor& actions = {},
                                 ControllerInput input = ControllerInput::kPredictions);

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
