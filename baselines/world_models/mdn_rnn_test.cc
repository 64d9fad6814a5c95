#include "baselines/world_models/mdn_rnn.h"

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include <cmath>
#include <iostream>

#include "core/torch_runtime.h"
#include "gtest/gtest.h"

namespace carnet::world_models {
namespace {

constexpr double kPi = 3.14159265358979323846;

MixtureParams Mixture(at::Tensor pi, at::Tensor mu, at::Tensor log_sigma) {
  return {pi.log(), mu, log_sigma};
}

TEST(MixtureNll, MatchesHandComputedTwoComponentsTwoDims) {
  // pi = (0.3, 0.7); component 0: mu (0, 0), sigma (1, 1); component 1: mu (1, -1), sigma (2, 0.5).
  // z = (0.5, 0.5). log N_0 = 2 (-0.125 - c) = -2.08787707, with c = log(2 pi)/2;
  // log N_1 = (-0.03125 - log 2 - c) + (-4.5 + log 2 - c) = -6.36912707;
  // NLL = -log(0.3 e^{-2.08787707} + 0.7 e^{-6.36912707}) = 3.26010008.
  const MixtureParams m =
      Mixture(torch::tensor({0.3, 0.7}, torch::kDouble), torch::tensor({0.0, 0.0, 1.0, -1.0}, torch::kDouble).view({2, 2}),
              torch::tensor({0.0, 0.0, std::log(2.0), std::log(0.5)}, torch::kDouble).view({2, 2}));
  const at::Tensor nll = MixtureNegLogLikelihood(m, torch::tensor({0.5, 0.5}, torch::kDouble));
  EXPECT_EQ(nll.dim(), 0);
  EXPECT_NEAR(nll.item<double>(), 3.2601000766248287, 1e-12);

  // Float32 agrees to float precision.
  const MixtureParams m32 = {m.log_pi.to(torch::kFloat), m.mu.to(torch::kFloat), m.log_sigma.to(torch::kFloat)};
  EXPECT_NEAR(MixtureNegLogLikelihood(m32, torch::tensor({0.5f, 0.5f})).item<float>(), 3.2601001, 2e-6);
}

// -log sum_k pi_k prod_d N(z_d | mu_kd, sigma_kd), literally, in double.
at::Tensor DirectNll(const MixtureParams& m, const at::Tensor& z) {
  const at::Tensor sigma = m.log_sigma.exp();
  const at::Tensor pdf = torch::exp(-0.5 * ((z.unsqueeze(-2) - m.mu) / sigma).square()) / (sigma * std::sqrt(2 * kPi));
  return -torch::log((m.log_pi.exp() * pdf.prod(-1)).sum(-1));
}

TEST(MixtureNll, MatchesDirectComputationWhereThatIsStable) {
  torch::manual_seed(7);
  const int64_t b = 16, g = 5, l = 6;
  const MixtureParams m = {torch::log_softmax(torch::randn({b, g}, torch::kDouble), -1),
                           torch::randn({b, g, l}, torch::kDouble),
                           0.3 * torch::randn({b, g, l}, torch::kDouble)};
  const at::Tensor z = torch::randn({b, l}, torch::kDouble);
  const at::Tensor stable = MixtureNegLogLikelihood(m, z);
  const at::Tensor direct = DirectNll(m, z);
  ASSERT_EQ(stable.sizes(), direct.sizes());
  EXPECT_LT((stable - direct).abs().max().item<double>(), 1e-10);
}

TEST(MixtureNll, StaysFiniteWhereTheDirectFormUnderflows) {
  // A target 60 sigmas from every mean: each density is ~e^{-1800}, 0 in double.
  const MixtureParams m = Mixture(torch::tensor({0.5, 0.5}, torch::kDouble),
                                  torch::tensor({0.0, 0.0, 1.0, 1.0}, torch::kDouble).view({2, 2}),
                                  torch::zeros({2, 2}, torch::kDouble));
  const at::Tensor z = torch::tensor({60.0, 60.0}, torch::kDouble);
  EXPECT_TRUE(std::isinf(DirectNll(m, z).item<double>()));
  // Exact value: NLL = -logsumexp_k(log 0.5 - sum_d (60 - mu_kd)^2 / 2 - 2c).
  const double c = 0.5 * std::log(2 * kPi);
  const double a0 = std::log(0.5) - 3600.0 - 2 * c, a1 = std::log(0.5) - 59.0 * 59.0 - 2 * c;
  const double expected = -(a1 + std::log1p(std::exp(a0 - a1)));
  EXPECT_NEAR(MixtureNegLogLikelihood(m, z).item<double>(), expected, 1e-9);
}

TEST(MdnRnn, HasTheSpecifiedParameterCount) {
  // LSTM(128 -> 256): 4*256*(128+256) + 2*4*256 = 395,264; head Linear(256 -> 257*5): 330,245.
  MdnRnn rnn(MdnRnnOptions{});
  int64_t n = 0;
  for (const auto& p : rnn->parameters()) n += p.numel();
  EXPECT_EQ(n, 395264 + 330245);
  // With the 9-way action one-hot the LSTM input grows by 9: + 4*256*9.
  MdnRnn conditioned(MdnRnnOptions{.conditioning = 9});
  n = 0;
  for (const auto& p : conditioned->parameters()) n += p.numel();
  EXPECT_EQ(n, 395264 + 330245 + 9216);
}

TEST(MdnRnn, CarriedStateEqualsOneLongSequence) {
  torch::manual_seed(3);
  MdnRnn rnn(MdnRnnOptions{.latent = 4, .conditioning = 2, .hidden = 8, .gaussians = 3});
  const at::Tensor x = torch::randn({2, 6, 6});
  const MdnRnnOutput whole = rnn->Forward(x);
  const MdnRnnOutput first = rnn->Forward(x.slice(1, 0, 4));
  const MdnRnnOutput rest = rnn->Forward(x.slice(1, 4, 6), first.state);
  EXPECT_TRUE(torch::allclose(whole.hidden.slice(1, 4, 6), rest.hidden, 1e-6, 1e-6));
  EXPECT_TRUE(torch::allclose(whole.mixture.mu.slice(1, 4, 6), rest.mixture.mu, 1e-6, 1e-6));
  // The exposed hidden sequence ends in the returned state, and the weights are a distribution.
  EXPECT_TRUE(torch::equal(whole.hidden.select(1, 5), whole.state.h.squeeze(0)));
  EXPECT_TRUE(torch::allclose(whole.mixture.log_pi.exp().sum(-1), torch::ones({2, 6}), 1e-6, 1e-6));
  EXPECT_EQ(whole.mixture.mu.sizes(), (std::vector<int64_t>{2, 6, 3, 4}));
}

TEST(SampleMixture, FollowsTheMixtureAndTheTemperature) {
  // 1-D, pi = (0.2, 0.8), means -5 and +5, sigma 0.5: far apart, so the sign tells the component.
  const int64_t n = 20000;
  const MixtureParams m = {torch::tensor({0.2f, 0.8f}).log().expand({n, 2}),
                           torch::tensor({-5.0f, 5.0f}).view({2, 1}).expand({n, 2, 1}),
                           torch::full({n, 2, 1}, std::log(0.5f))};
  at::Generator gen = at::detail::createCPUGenerator(11);
  const at::Tensor z = SampleMixture(m, 1.0, gen).squeeze(-1);
  const at::Tensor right = z > 0;
  const double frac = right.to(torch::kDouble).mean().item<double>();
  EXPECT_NEAR(frac, 0.8, 4 * std::sqrt(0.16 / n));  // 4 standard errors
  const at::Tensor upper = z.masked_select(right);
  EXPECT_NEAR(upper.mean().item<double>(), 5.0, 4 * 0.5 / std::sqrt(0.8 * n));
  EXPECT_NEAR(upper.std().item<double>(), 0.5, 0.02);

  // tau = 0.5 sharpens the weights (0.2^2 : 0.8^2 = 1:16) and scales sigma by sqrt(0.5).
  const at::Tensor cold = SampleMixture(m, 0.5, gen).squeeze(-1);
  EXPECT_NEAR((cold > 0).to(torch::kDouble).mean().item<double>(), 16.0 / 17.0, 4 * std::sqrt(0.06 / n));
  EXPECT_NEAR(cold.masked_select(cold > 0).std().item<double>(), 0.5 * std::sqrt(0.5), 0.02);

  // tau = 0: the most likely component's mean, exactly.
  EXPECT_TRUE(torch::equal(SampleMixture(m, 0.0, gen).squeeze(-1), torch::full({n}, 5.0f)));
}

TEST(SampleMixture, SameSeedSameDraws) {
  torch::manual_seed(5);
  const MixtureParams m = {torch::log_softmax(torch::randn({3, 4, 5}), -1), torch::randn({3, 4, 5, 7}),
                           torch::randn({3, 4, 5, 7})};
  at::Generator a = at::detail::createCPUGenerator(42);
  at::Generator b = at::detail::createCPUGenerator(42);
  const at::Tensor za = SampleMixture(m, 1.15, a);
  EXPECT_EQ(za.sizes(), (std::vector<int64_t>{3, 4, 7}));
  EXPECT_TRUE(torch::equal(za, SampleMixture(m, 1.15, b)));
  EXPECT_FALSE(torch::equal(za, SampleMixture(m, 1.15, a)));  // the stream moves on
}

// Four 8-D latent sequences of 8 steps (smooth, distinct phases): the MDN-RNN
// must learn them far below the NLL of an untrained model.
TEST(MdnRnn, OverfitsATinySequenceSet) {
  SetTorchThreads(1);  // tiny ops: threading only costs here
  torch::manual_seed(1);
  const int64_t b = 4, t = 8, l = 8;
  const at::Tensor steps = torch::arange(t, torch::kFloat).view({1, t, 1});
  const at::Tensor phase = torch::arange(b, torch::kFloat).view({b, 1, 1}) * 1.3;
  const at::Tensor freq = (torch::arange(l, torch::kFloat).view({1, 1, l}) + 1) * 0.35;
  const at::Tensor z = torch::sin(steps * freq + phase);  // [B, T, L]
  MdnRnn rnn(MdnRnnOptions{.latent = l, .hidden = 64, .gaussians = 5});
  torch::optim::Adam opt(rnn->parameters(), torch::optim::AdamOptions(3e-3));
  auto loss_fn = [&] {
    const MdnRnnOutput out = rnn->Forward(z.slice(1, 0, t - 1));
    return MixtureNegLogLikelihood(out.mixture, z.slice(1, 1, t)).mean();
  };
  const double initial = loss_fn().item<double>();
  for (int i = 0; i < 350; ++i) {
    opt.zero_grad();
    const at::Tensor loss = loss_fn();
    loss.backward();
    torch::nn::utils::clip_grad_norm_(rnn->parameters(), 1.0);
    opt.step();
  }
  const double final_nll = loss_fn().item<double>();
  EXPECT_GT(initial, 5.0);
  // -10 nats over 8 dims: the predictive sigma is well below the data spread (~0.7).
  EXPECT_LT(final_nll, -10.0) << "initial " << initial;
  std::cout << "overfit: initial NLL " << initial << ", final " << final_nll << "\n";
}

}  // namespace
}  // namespace carnet::world_models
