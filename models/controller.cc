#include "models/controller.h"

#include <torch/nn.h>
#include <torch/utils.h>

namespace carnet::models {

ImitationHeadImpl::ImitationHeadImpl(int input_dim, const ControllerOptions& options) {
  torch::nn::Sequential fc;
  int width = input_dim;
  for (int hidden : options.hidden) {
    fc->push_back(torch::nn::Linear(width, hidden));
    fc->push_back(torch::nn::ReLU());
    width = hidden;
  }
  fc->push_back(torch::nn::Linear(width, options.num_actions));
  fc_ = register_module("fc", fc);
}

at::Tensor ImitationHeadImpl::forward(const at::Tensor& features) { return fc_->forward(features); }

ImitationControllerImpl::ImitationControllerImpl(Carnet backbone, ControllerOptions options)
    : backbone_(register_module("backbone", std::move(backbone))) {
  for (at::Tensor& p : backbone_->parameters()) p.set_requires_grad(false);
  backbone_->eval();
  imitation_ = register_module("imitation", ImitationHead(2 * backbone_->latent_dim(), options));
}

namespace {

// The head's input from the latents (B, T, L) and the predictions (B, T-1, L).
at::Tensor Select(const CarnetOutput& out, ControllerInput input) {
  const at::Tensor& z = out.latents;
  const at::Tensor& pred = out.pred_latents;
  TORCH_CHECK(z.size(1) >= 3, "ImitationController: needs windows of at least 3 frames");
  const int64_t steps = z.size(1);  // pred holds l(t|t-1) for t = 1..T-1 at index t-1
  switch (input) {
    case ControllerInput::kPredictions:
      return torch::cat({pred.select(1, steps - 3), pred.select(1, steps - 2)}, 1);
    case ControllerInput::kCodes:
      return torch::cat({z.select(1, steps - 3), z.select(1, steps - 2)}, 1);
    case ControllerInput::kCodeAndPrediction:
      return torch::cat({z.select(1, steps - 2), pred.select(1, steps - 2)}, 1);
  }
  TORCH_CHECK(false, "ImitationController: unknown input");
}

}  // namespace

void ImitationControllerImpl::train(bool on) {
  torch::nn::Module::train(on);
  backbone_->eval();
}

at::Tensor ImitationControllerImpl::Features(const at::Tensor& frames, const at::Tensor& sensors,
                                             const at::Tensor& actions, ControllerInput input) {
  torch::NoGradGuard no_grad;
  return Select(backbone_->PredictLatents(frames, sensors, actions), input);
}

at::Tensor ImitationControllerImpl::FeaturesFromLatents(const at::Tensor& latents, const at::Tensor& sensors,
                                                        const at::Tensor& actions, ControllerInput input) {
  torch::NoGradGuard no_grad;
  return Select(backbone_->PredictFromLatents(latents, sensors, actions), input);
}

at::Tensor ImitationControllerImpl::forward(const at::Tensor& frames, const at::Tensor& sensors,
                                            const at::Tensor& actions) {
  return imitation_(Features(frames, sensors, actions));
}

at::Tensor ImitationLoss(const at::Tensor& logits, const at::Tensor& labels, const at::Tensor& class_weights) {
  auto options = torch::nn::functional::CrossEntropyFuncOptions();
  if (class_weights.defined()) options.weight(class_weights.to(logits.dtype()));
  return torch::nn::functional::cross_entropy(logits, labels, options);
}

}  // namespace carnet::models
