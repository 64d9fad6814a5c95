// The World Models VAE (SPEC 1.5): CARNet's convolutional autoencoder
// (models::Autoencoder, built from the same Architecture, so the conv layers
// are the same code and the same parameter names) plus the probabilistic
// part: the flattened encoder output feeds Linear(L, L) heads for mu and
// log-sigma, z = mu + sigma * eps, and z is decoded by the autoencoder's
// decoder. In eval mode the latent is mu (no noise).
#ifndef CARNET_BASELINES_WORLD_MODELS_VAE_H_
#define CARNET_BASELINES_WORLD_MODELS_VAE_H_

#include <ATen/core/Generator.h>
#include <ATen/core/Tensor.h>
#include <torch/nn/module.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/pimpl.h>

#include "losses/ms_ssim.h"
#include "models/architecture.h"
#include "models/autoencoder.h"

namespace carnet::world_models {

// q(z | x) = N(mu, diag(exp(log_sigma))^2), each [N, L].
struct Posterior {
  at::Tensor mu;
  at::Tensor log_sigma;
};

struct VaeOutput {
  Posterior posterior;
  at::Tensor z;               // [N, L]: a reparameterised draw (train mode) or mu (eval mode)
  at::Tensor reconstruction;  // [N, 1, H, W]
};

class VaeImpl : public torch::nn::Module {
 public:
  // `arch` must be valid (models::ValidateArchitecture); parsed ones are.
  explicit VaeImpl(models::Architecture arch);

  // (N, 1, H, W) -> q(z | x).
  Posterior Encode(const at::Tensor& images);
  // (N, L) -> (N, 1, H, W).
  at::Tensor Decode(const at::Tensor& z);
  // Encode, take z (a draw from `generator` in train mode, mu in eval mode), decode.
  VaeOutput Forward(const at::Tensor& images, at::Generator& generator);

  models::Autoencoder& autoencoder() { return autoencoder_; }
  int latent_dim() const { return latent_; }

 private:
  int latent_;
  models::Autoencoder autoencoder_{nullptr};
  torch::nn::Linear mu_head_{nullptr};
  torch::nn::Linear log_sigma_head_{nullptr};
};
TORCH_MODULE(Vae);

// z = mu + exp(log_sigma) * eps with eps ~ N(0, I) from `generator` (a CPU
// generator; eps is moved to mu's device). Differentiable in mu and log_sigma.
at::Tensor Reparameterise(const Posterior& posterior, at::Generator& generator);

// KL(q(z|x) || N(0, I)) per image, summed over latent dimensions:
// -0.5 * sum_d (1 + 2 log_sigma - mu^2 - sigma^2). Shape [N].
at::Tensor KlDivergence(const Posterior& posterior);

enum class ReconstructionLoss {
  kSse,     // squared error summed over an image's pixels, mean over the batch (the World Models reference)
  kMsSsim,  // 1 - MS-SSIM, a mean in [0, 1] (CARNet's loss; not in the paper for World Models)
  kMse,     // mean squared error over pixels
};

// The defaults are the loss of the World Models authors' ConvVAE (Ha and
// Schmidhuber, "World Models", 2018, and its code; ctallec/world-models uses
// the same sums): reconstruction = per-image sum of squared errors, KL summed
// over the latent dimensions and floored per image at kl_tolerance * L
// ("free bits": below kl_tolerance nats per dimension the KL costs nothing),
// loss = reconstruction + KL. The paper says only that both models share the
// convolutional layers, so the baseline keeps its authors' loss. A mean
// reconstruction (in [0, 1]) against a summed KL weighs the KL about H * W
// times more per pixel: the posterior collapses (reports/results/
// investigations/world_models_posterior_collapse).
struct VaeLossOptions {
  ReconstructionLoss reconstruction = ReconstructionLoss::kSse;
  // Levels etc. for kMsSsim; 64x64 inputs need levels <= 3 (losses::MaxLevelsFor).
  losses::MsSsimOptions ms_ssim;
  double kl_tolerance = 0.5;  // nats per latent dimension below which the KL is not penalised (0: off)
  double kl_weight = 1.0;     // multiplies the (floored) KL term
};

struct VaeLoss {
  at::Tensor total;           // reconstruction + kl_weight * mean(max(KL_i, kl_tolerance * L)), 0-d
  at::Tensor reconstruction;  // 0-d
  at::Tensor kl;              // mean over the batch of KlDivergence, not floored (what z carries), 0-d
};

// The per-batch loss of the VAE stage: images (N, 1, H, W) in [0, 1].
VaeLoss VaeBatchLoss(Vae& vae, const at::Tensor& images, const VaeLossOptions& options,
                     at::Generator& generator);

}  // namespace carnet::world_models

#endif  // CARNET_BASELINES_WORLD_MODELS_VAE_H_
