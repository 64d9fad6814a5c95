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

// The head's input from the predicted latents (B, T-1, L): the last two.
at::Tensor LastTwo(const at::Tensor& pred) {
  TORCH_CHECK(pred.size(1) >= 2, "ImitationController: needs windows of at least 3 frames");
  const int64_t steps = pred.size(1);
  return torch::cat({pred.select(1, steps - 2), pred.select(1, steps - 1)}, 1);
}

}  // namespace

void ImitationControllerImpl::train(bool on) {
  torch::nn::Module::train(on);
  backbone_->eval();
}

at::Tensor ImitationControllerImpl::Features(const at::Tensor& frames, const at::Tensor& sensors,
                                             const at::Tensor& actions) {
  torch::NoGradGuard no_grad;
  return LastTwo(backbone_->PredictLatents(frames, sensors, actions).pred_latents);
}

at::Tensor ImitationControllerImpl::FeaturesFromLatents(const at::Tensor& latents, const at::Tensor& sensors,
                                                        const at::Tensor& actions) {
  torch::NoGradGuard no_grad;
  return LastTwo(backbone_->PredictFromLatents(latents, sensors, actions).pred_latents);
}

at::Tensor ImitationControllerImpl::EncoderFeatures(const at::Tensor& frames) {
  torch::NoGradGuard no_grad;
  TORCH_CHECK(frames.dim() == 5 && frames.size(1) >= 3, "ImitationController: frames must be (B, T>=3, C, H, W), got ",
              frames.sizes());
  const int64_t steps = frames.size(1);
  const at::Tensor z =
      backbone_->autoencoder()->Encode(frames.flatten(0, 1)).view({frames.size(0), steps, backbone_->latent_dim()});
  return torch::cat({z.select(1, steps - 3), z.select(1, steps - 2)}, 1);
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
