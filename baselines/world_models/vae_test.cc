#include "baselines/world_models/vae.h"

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <vector>
#include <iostream>

#include "baselines/world_models/testing.h"
#include "core/torch_runtime.h"
#include "gtest/gtest.h"
#include "models/state_dict.h"

namespace carnet::world_models {
namespace {

TEST(KlDivergence, MatchesTheClosedFormAndAMonteCarloEstimate) {
  torch::manual_seed(2);
  const Posterior q = {torch::randn({3, 4}, torch::kDouble), 0.5 * torch::randn({3, 4}, torch::kDouble)};
  // KL(N(mu, s^2) || N(0, 1)) = log(1/s) + (s^2 + mu^2)/2 - 1/2 per dimension.
  const at::Tensor s = q.log_sigma.exp();
  const at::Tensor closed = (-s.log() + 0.5 * (s.square() + q.mu.square()) - 0.5).sum(-1);
  const at::Tensor kl = KlDivergence(q);
  ASSERT_EQ(kl.sizes(), (std::vector<int64_t>{3}));
  EXPECT_LT((kl - closed).abs().max().item<double>(), 1e-12);
  // Hand value for one dimension: mu = 1, sigma = 2: log(1/2) + (4 + 1)/2 - 1/2 = 1.30685282.
  const Posterior one = {torch::ones({1, 1}, torch::kDouble), torch::full({1, 1}, std::log(2.0), torch::kDouble)};
  EXPECT_NEAR(KlDivergence(one).item<double>(), 2.0 - std::log(2.0), 1e-12);

  // E_q[log q(z) - log p(z)] over 400k reparameterised draws of the first row.
  at::Generator gen = at::detail::createCPUGenerator(9);
  const int64_t n = 400000;
  const Posterior row = {q.mu.slice(0, 0, 1).expand({n, 4}), q.log_sigma.slice(0, 0, 1).expand({n, 4})};
  const at::Tensor z = Reparameterise(row, gen);
  const at::Tensor eps = (z - row.mu) / row.log_sigma.exp();
  const at::Tensor log_ratio = (-0.5 * eps.square() - row.log_sigma + 0.5 * z.square()).sum(-1);
  const double standard_error = log_ratio.std().item<double>() / std::sqrt(static_cast<double>(n));
  EXPECT_NEAR(log_ratio.mean().item<double>(), kl[0].item<double>(), 4 * standard_error);
}

TEST(Reparameterise, DrawsFromThePosteriorAndIsSeeded) {
  const int64_t n = 100000;
  const Posterior q = {torch::tensor({1.5f, -2.0f}).expand({n, 2}),
                       torch::tensor({std::log(0.5f), std::log(3.0f)}).expand({n, 2})};
  at::Generator gen = at::detail::createCPUGenerator(4);
  const at::Tensor z = Reparameterise(q, gen);
  EXPECT_NEAR(z.select(1, 0).mean().item<float>(), 1.5f, 4 * 0.5f / std::sqrt(float(n)));
  EXPECT_NEAR(z.select(1, 1).mean().item<float>(), -2.0f, 4 * 3.0f / std::sqrt(float(n)));
  EXPECT_NEAR(z.select(1, 0).std().item<float>(), 0.5f, 0.01f);
  EXPECT_NEAR(z.select(1, 1).std().item<float>(), 3.0f, 0.05f);
  at::Generator again = at::detail::createCPUGenerator(4);
  EXPECT_TRUE(torch::equal(z, Reparameterise(q, again)));
}

TEST(Vae, ReusesTheAutoencoderLayersAndAddsTwoHeads) {
  ASSERT_OK_AND_ASSIGN_WM(const models::Architecture arch, models::BuiltinArchitecture("ae_256_128"));
  Vae vae(arch);
  // 296,775 (SPEC 1.1) + 2 * Linear(128, 128) = 2 * 16,512.
  EXPECT_EQ(models::CountParameters(*vae), 296775 + 2 * 16512);
  EXPECT_EQ(models::CountParameters(*vae->autoencoder()), 296775);
  const TensorDict state = models::ModuleStateDict(*vae);
  EXPECT_EQ(state.count("autoencoder.encoder.0.weight"), 1u);
  EXPECT_EQ(state.count("mu.weight"), 1u);
  EXPECT_EQ(state.count("log_sigma.bias"), 1u);
  EXPECT_EQ(vae->latent_dim(), 128);
}

TEST(Vae, EvalModeUsesTheMeanTrainModeSamples) {
  torch::manual_seed(6);
  Vae vae(TinyArchitecture());
  const at::Tensor x = TinyImages(4);
  at::Generator gen = at::detail::createCPUGenerator(1);
  vae->eval();
  const VaeOutput eval = vae->Forward(x, gen);
  EXPECT_TRUE(torch::equal(eval.z, eval.posterior.mu));
  EXPECT_TRUE(torch::equal(eval.reconstruction, vae->Decode(eval.posterior.mu)));
  vae->train();
  at::Generator a = at::detail::createCPUGenerator(8), b = at::detail::createCPUGenerator(8);
  const VaeOutput one = vae->Forward(x, a);
  const VaeOutput two = vae->Forward(x, b);
  EXPECT_FALSE(torch::equal(one.z, one.posterior.mu));
  EXPECT_TRUE(torch::equal(one.z, two.z));
  EXPECT_TRUE(torch::equal(one.reconstruction, two.reconstruction));
}

// The default loss is the World Models reference's, recomputed here by hand
// in double precision: per image the sum of squared errors and the KL
// floored at kl_tolerance * L, each averaged over the batch.
TEST(VaeBatchLoss, IsTheReferenceLossByDefault) {
  torch::manual_seed(6);
  Vae vae(TinyArchitecture());
  vae->eval();  // z = mu, so the terms can be recomputed here
  const at::Tensor x = TinyImages(4);
  at::Generator gen = at::detail::createCPUGenerator(1);
  const VaeOutput out = vae->Forward(x, gen);
  const int64_t n = x.size(0), latent = vae->latent_dim();
  const at::Tensor r = out.reconstruction.to(torch::kDouble).contiguous(), xd = x.to(torch::kDouble).contiguous();
  const at::Tensor mu = out.posterior.mu.to(torch::kDouble), ls = out.posterior.log_sigma.to(torch::kDouble);
  std::vector<double> sse(n, 0.0), kl(n, 0.0);
  for (int64_t i = 0; i < n; ++i) {
    const double* ri = r[i].data_ptr<double>();
    const double* xi = xd[i].data_ptr<double>();
    for (int64_t p = 0; p < r[i].numel(); ++p) sse[i] += (ri[p] - xi[p]) * (ri[p] - xi[p]);
    for (int64_t d = 0; d < latent; ++d) {
      const double m = mu[i][d].item<double>(), l = ls[i][d].item<double>();
      kl[i] += -0.5 * (1 + 2 * l - m * m - std::exp(2 * l));
    }
  }
  // A tolerance between the images' KLs, so that the floor holds for some
  // images and not for others.
  std::vector<double> sorted = kl;
  std::sort(sorted.begin(), sorted.end());
  ASSERT_LT(sorted[1], sorted[2]);
  VaeLossOptions options;
  EXPECT_EQ(options.reconstruction, ReconstructionLoss::kSse);
  EXPECT_EQ(options.kl_tolerance, 0.5);
  EXPECT_EQ(options.kl_weight, 1.0);
  for (double tolerance : {0.5, 0.5 * (sorted[1] + sorted[2]) / latent}) {
    options.kl_tolerance = tolerance;
    double mean_sse = 0, mean_kl = 0, mean_floored = 0;
    for (int64_t i = 0; i < n; ++i) {
      mean_sse += sse[i] / n;
      mean_kl += kl[i] / n;
      mean_floored += std::max(kl[i], tolerance * latent) / n;
    }
    const VaeLoss loss = VaeBatchLoss(vae, x, options, gen);
    // float32 against double: a few ulps of each sum.
    EXPECT_NEAR(loss.reconstruction.item<double>(), mean_sse, 1e-6 * mean_sse) << tolerance;
    EXPECT_NEAR(loss.kl.item<double>(), mean_kl, 1e-5 * std::max(1.0, mean_kl)) << tolerance;
    EXPECT_NEAR(loss.total.item<double>(), mean_sse + mean_floored, 1e-6 * (mean_sse + mean_floored)) << tolerance;
  }
  // The other reconstructions and a weight.
  options.kl_tolerance = 0;
  options.kl_weight = 0.25;
  options.reconstruction = ReconstructionLoss::kMsSsim;
  options.ms_ssim.levels = 2;  // 32x32 allows 2 (losses::MaxLevelsFor)
  const VaeLoss ms = VaeBatchLoss(vae, x, options, gen);
  const at::Tensor recon = losses::MsSsimLoss(out.reconstruction, x, options.ms_ssim);
  EXPECT_NEAR(ms.reconstruction.item<float>(), recon.item<float>(), 1e-6);
  EXPECT_NEAR(ms.total.item<float>(), recon.item<float>() + 0.25f * KlDivergence(out.posterior).mean().item<float>(),
              1e-5);
  options.reconstruction = ReconstructionLoss::kMse;
  EXPECT_NEAR(VaeBatchLoss(vae, x, options, gen).reconstruction.item<float>(),
              (out.reconstruction - x).square().mean().item<float>(), 1e-7);
}

// Six 64x64 images of a bright 16x16 square over a gradient.
at::Tensor Squares64() {
  at::Tensor images = torch::linspace(0.1, 0.4, 64).view({1, 1, 1, 64}).repeat({6, 1, 64, 1});
  for (int64_t i = 0; i < 6; ++i) {
    images.index_put_({i, 0, torch::indexing::Slice(8 + 6 * i, 24 + 6 * i),
                       torch::indexing::Slice(4 + 7 * i, 20 + 7 * i)},
                      0.9);
  }
  return images;
}

// The 64x64 CPU profile's VAE with the default MS-SSIM reconstruction (3
// levels at 64x64) must reconstruct six images: from 1 - MS-SSIM > 0.9 to
// well below. The posterior starts narrow (sigma = e^-3) so that the
// decoder does not first learn the mean image from pure noise.
TEST(Vae, OverfitsATinyImageSet) {
  SetTorchThreads(1);  // a convergence check: fastest on a busy machine
  torch::manual_seed(3);
  ASSERT_OK_AND_ASSIGN_WM(const models::Architecture arch, models::BuiltinArchitecture("ae_64_64"));
  Vae vae(arch);
  {
    torch::NoGradGuard no_grad;
    vae->named_parameters()["log_sigma.bias"].fill_(-3.0);
  }
  const at::Tensor x = Squares64();
  at::Generator gen = at::detail::createCPUGenerator(5);
  VaeLossOptions options;
  options.reconstruction = ReconstructionLoss::kMsSsim;
  options.ms_ssim.levels = 3;
  options.kl_tolerance = 0;
  options.kl_weight = 1e-4;
  torch::optim::Adam opt(vae->parameters(), torch::optim::AdamOptions(3e-3));
  VaeLoss first, last;
  for (int i = 0; i < 60; ++i) {
    opt.zero_grad();
    const VaeLoss loss = VaeBatchLoss(vae, x, options, gen);
    loss.total.backward();
    opt.step();
    if (i == 0) first = loss;
    last = loss;
  }
  vae->eval();
  torch::NoGradGuard no_grad;
  const double eval_loss =
      losses::MsSsimLoss(vae->Forward(x, gen).reconstruction, x, options.ms_ssim).item<double>();
  std::cout << "vae overfit: 1 - MS-SSIM " << first.reconstruction.item<double>() << " -> "
            << last.reconstruction.item<double>() << " (eval " << eval_loss << "), KL " << first.kl.item<double>()
            << " -> " << last.kl.item<double>() << "\n";
  EXPECT_GT(first.reconstruction.item<double>(), 0.9);
  EXPECT_LT(last.reconstruction.item<double>(), 0.35);
  EXPECT_LT(eval_loss, 0.5);
  EXPECT_TRUE(std::isfinite(last.kl.item<double>()));
}

// The same six images under two loss scales, from the same start: the
// reference loss (per-image SSE, KL floored at 0.5 nats per dimension) keeps
// information in z and reconstructions that follow their inputs; 1 - MS-SSIM
// (a mean in [0, 1]) against the KL summed over the dimensions, the scale
// that collapsed the cpu runs, drives the posterior onto the prior.
struct Trained {
  double kl_per_dim, spread_ratio, first_reconstruction, last_reconstruction;
};
Trained TrainOnSquares(const VaeLossOptions& options) {
  torch::manual_seed(3);
  const models::Architecture arch = *models::BuiltinArchitecture("ae_64_64");
  Vae vae(arch);
  const at::Tensor x = Squares64();
  at::Generator gen = at::detail::createCPUGenerator(5);
  torch::optim::Adam opt(vae->parameters(), torch::optim::AdamOptions(1e-3));
  Trained t{};
  for (int i = 0; i < 150; ++i) {
    opt.zero_grad();
    const VaeLoss loss = VaeBatchLoss(vae, x, options, gen);
    loss.total.backward();
    opt.step();
    if (i == 0) t.first_reconstruction = loss.reconstruction.item<double>();
    t.last_reconstruction = loss.reconstruction.item<double>();
  }
  vae->eval();
  torch::NoGradGuard no_grad;
  const VaeOutput out = vae->Forward(x, gen);
  t.kl_per_dim = KlDivergence(out.posterior).mean().item<double>() / vae->latent_dim();
  auto spread = [](const at::Tensor& images) { return images.std(0, /*unbiased=*/false).mean().item<double>(); };
  t.spread_ratio = spread(out.reconstruction) / spread(x);
  return t;
}

TEST(Vae, TheReferenceLossKeepsInformationWhereTheMeanScaleCollapses) {
  SetTorchThreads(1);
  const Trained reference = TrainOnSquares(VaeLossOptions{});
  VaeLossOptions mean_scale;
  mean_scale.reconstruction = ReconstructionLoss::kMsSsim;
  mean_scale.ms_ssim.levels = 3;
  mean_scale.kl_tolerance = 0;
  const Trained collapsed = TrainOnSquares(mean_scale);
  std::cout << "reference loss: SSE " << reference.first_reconstruction << " -> " << reference.last_reconstruction
            << ", KL per dim " << reference.kl_per_dim << ", spread ratio " << reference.spread_ratio
            << "; mean scale: 1 - MS-SSIM " << collapsed.first_reconstruction << " -> "
            << collapsed.last_reconstruction << ", KL per dim " << collapsed.kl_per_dim << ", spread ratio "
            << collapsed.spread_ratio << "\n";
  EXPECT_LT(reference.last_reconstruction, 0.5 * reference.first_reconstruction);
  EXPECT_GT(reference.kl_per_dim, 0.2);
  EXPECT_GT(reference.spread_ratio, 0.5);
  EXPECT_LT(collapsed.kl_per_dim, 0.05);
  EXPECT_LT(collapsed.kl_per_dim, 0.1 * reference.kl_per_dim);
}

}  // namespace
}  // namespace carnet::world_models
