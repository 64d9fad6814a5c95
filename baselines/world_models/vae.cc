#include "baselines/world_models/vae.h"

#include <torch/nn.h>

namespace carnet::world_models {

VaeImpl::VaeImpl(models::Architecture arch) : latent_(arch.latent_dim()) {
  autoencoder_ = register_module("autoencoder", models::Autoencoder(std::move(arch)));
  mu_head_ = register_module("mu", torch::nn::Linear(latent_, latent_));
  log_sigma_head_ = register_module("log_sigma", torch::nn::Linear(latent_, latent_));
}

Posterior VaeImpl::Encode(const at::Tensor& images) {
  const at::Tensor features = autoencoder_->Encode(images);
  return {mu_head_->forward(features), log_sigma_head_->forward(features)};
}

at::Tensor VaeImpl::Decode(const at::Tensor& z) { return autoencoder_->Decode(z); }

VaeOutput VaeImpl::Forward(const at::Tensor& images, at::Generator& generator) {
  VaeOutput out;
  out.posterior = Encode(images);
  out.z = is_training() ? Reparameterise(out.posterior, generator) : out.posterior.mu;
  out.reconstruction = Decode(out.z);
  return out;
}

at::Tensor Reparameterise(const Posterior& posterior, at::Generator& generator) {
  const at::Tensor eps =
      torch::randn(posterior.mu.sizes(), generator, torch::TensorOptions().dtype(posterior.mu.scalar_type()))
          .to(posterior.mu.device());
  return posterior.mu + torch::exp(posterior.log_sigma) * eps;
}

at::Tensor KlDivergence(const Posterior& posterior) {
  const at::Tensor& ls = posterior.log_sigma;
  return -0.5 * (1 + 2 * ls - posterior.mu.square() - torch::exp(2 * ls)).sum(-1);
}

VaeLoss VaeBatchLoss(Vae& vae, const at::Tensor& images, const VaeLossOptions& options,
                     at::Generator& generator) {
  const VaeOutput out = vae->Forward(images, generator);
  VaeLoss loss;
  switch (options.reconstruction) {
    case ReconstructionLoss::kSse:
      loss.reconstruction = (out.reconstruction - images).square().flatten(1).sum(1).mean();
      break;
    case ReconstructionLoss::kMse:
      loss.reconstruction = torch::mse_loss(out.reconstruction, images);
      break;
    case ReconstructionLoss::kMsSsim:
      loss.reconstruction = losses::MsSsimLoss(out.reconstruction, images, options.ms_ssim);
      break;
  }
  const at::Tensor kl = KlDivergence(out.posterior);  // [N]
  loss.kl = kl.mean();
  // Floored per image before the batch mean, as the reference does.
  const at::Tensor floored = torch::clamp_min(kl, options.kl_tolerance * vae->latent_dim());
  loss.total = loss.reconstruction + options.kl_weight * floored.mean();
  return loss;
}

}  // namespace carnet::world_models
