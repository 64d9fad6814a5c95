// The fast layers (models/fast_layers.h) against the golden autoencoder
// fixtures. Eval mode must match them within the README's tolerances. Train
// mode (batch statistics over 2 images through 13 batch norms) is
// ill-conditioned in float32: the reference's own outputs lie 3e-5 to 1e-4
// from the same function computed in float64, and a one-ulp change of the
// input moves them as much. There the fast path is compared with float64
// (a real difference in the computation would be orders of magnitude
// further) beside LibTorch's own layers on the same machine.
#include <torch/types.h>
#include <torch/utils.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/torch_runtime.h"
#include "gtest/gtest.h"
#include "models/autoencoder.h"
#include "models/fast_layers.h"
#include "models/testing.h"
#include "models/state_dict.h"

namespace carnet::models {
namespace {

Autoencoder LoadAe(const std::string& name, const TensorDict& golden, bool fast) {
  SetFastLayers(fast);  // read when the modules are built and when they run
  auto arch = BuiltinArchitecture(name);
  EXPECT_TRUE(arch.ok()) << arch.status();
  Autoencoder ae(*arch);
  EXPECT_TRUE(LoadStateDict(*ae, SubDict(golden, "param."), ReferenceNameRules(), name).ok());
  return ae;
}

struct Outputs {
  at::Tensor latent, recon;
};

Outputs Forward(Autoencoder& ae, const at::Tensor& input, bool fast, bool train) {
  SetFastLayers(fast);
  torch::NoGradGuard no_grad;
  ae->train(train);
  at::Tensor z = ae->Encode(input);
  return {z.to(at::kDouble), ae->Decode(z).to(at::kDouble)};
}

class FastLayersGolden : public ::testing::TestWithParam<std::string> {
 protected:
  void TearDown() override { SetFastLayers(false); }
};

TEST_P(FastLayersGolden, EvalModeMatchesTheReferenceWithinTolerance) {
  const std::string name = "ae_256_" + GetParam();
  const TensorDict golden = LoadGolden(name);
  Autoencoder ae = LoadAe(name, golden, /*fast=*/true);
  const Outputs got = Forward(ae, golden.at("input"), /*fast=*/true, /*train=*/false);
  EXPECT_LT(MaxAbsDiff(got.latent, golden.at("latent")), kLatentTolerance);
  EXPECT_LT(MaxAbsDiff(got.recon, golden.at("recon")), kImageTolerance);
}

// How far one float32 rounding of the input moves the train-mode outputs
// (float64 throughout): the conditioning that any float32 computation of
// this function, on any CPU, is subject to.
Outputs InputUlpSensitivity(Autoencoder& exact, const at::Tensor& input64, const Outputs& truth) {
  torch::NoGradGuard no_grad;
  torch::manual_seed(7);
  double latent = 0, recon = 0;
  for (int k = 0; k < 2; ++k) {
    const at::Tensor sign = torch::randint(0, 2, input64.sizes(), at::kDouble) * 2 - 1;
    const Outputs moved = Forward(exact, input64 * (1 + sign * std::ldexp(1.0, -24)), /*fast=*/false, /*train=*/true);
    latent = std::max(latent, MaxAbsDiff(moved.latent, truth.latent));
    recon = std::max(recon, MaxAbsDiff(moved.recon, truth.recon));
  }
  return {torch::tensor(latent), torch::tensor(recon)};
}

// Train mode, against the same function in float64: the fixture (PyTorch on
// the machine that wrote it), LibTorch's own layers and the fast layers on
// this machine. Measured on one machine under four dispatch caps (ci/isa_caps:
// AVX-512, AVX2, AVX, SSE4.1), both of ours lie 7.5e-6 to 3.05e-4 (latent)
// and 5e-5 to 1.04e-3 (image) from float64, and which of the two is closer
// changes with the cap: each is one float32 sample of an ill-conditioned
// function, 0.3 to 5.5x the movement one input ulp causes. The golden
// README's train-mode tolerance is the bound, and the test checks that it
// covers sqrt(13) (one per batch norm) independent roundings of that size.
TEST_P(FastLayersGolden, TrainModeIsWithinTheTrainTolerancesOfFloat64) {
  const std::string name = "ae_256_" + GetParam();
  const TensorDict golden = LoadGolden(name);
  const at::Tensor input = golden.at("input");
  Autoencoder exact = LoadAe(name, golden, /*fast=*/false);
  exact->to(at::kDouble);
  const at::Tensor input64 = input.to(at::kDouble);
  const Outputs truth = Forward(exact, input64, /*fast=*/false, /*train=*/true);
  const Outputs ulp = InputUlpSensitivity(exact, input64, truth);
  Autoencoder plain = LoadAe(name, golden, /*fast=*/false);
  const Outputs lib = Forward(plain, input, /*fast=*/false, /*train=*/true);
  Autoencoder fast = LoadAe(name, golden, /*fast=*/true);
  const Outputs got = Forward(fast, input, /*fast=*/true, /*train=*/true);

  const double ulp_latent = ulp.latent.item<double>(), ulp_recon = ulp.recon.item<double>();
  const double ref_latent = MaxAbsDiff(golden.at("latent_train"), truth.latent);
  const double lib_latent = MaxAbsDiff(lib.latent, truth.latent);
  const double fast_latent = MaxAbsDiff(got.latent, truth.latent);
  const double ref_recon = MaxAbsDiff(golden.at("recon_train"), truth.recon);
  const double lib_recon = MaxAbsDiff(lib.recon, truth.recon);
  const double fast_recon = MaxAbsDiff(got.recon, truth.recon);
  std::printf("%s train mode, max |x - float64|: latent fixture %.3g libtorch %.3g fast %.3g (one input ulp: %.3g); "
              "recon fixture %.3g libtorch %.3g fast %.3g (one input ulp: %.3g)\n",
              name.c_str(), ref_latent, lib_latent, fast_latent, ulp_latent, ref_recon, lib_recon, fast_recon,
              ulp_recon);
  EXPECT_LT(fast_latent, kTrainLatentTolerance);
  EXPECT_LT(fast_recon, kTrainImageTolerance);
  EXPECT_LT(lib_latent, kTrainLatentTolerance);
  EXPECT_LT(lib_recon, kTrainImageTolerance);
  // The float64 value is the reference's function: the fixture lies within
  // the train-mode tolerance of it (the two BN modes differ by > 1e-3,
  // autoencoder_test).
  EXPECT_LT(ref_latent, kTrainLatentTolerance);
  EXPECT_LT(ref_recon, kTrainImageTolerance);
  // The tolerance is not tighter than the conditioning allows.
  EXPECT_GE(kTrainLatentTolerance, std::sqrt(13.0) * ulp_latent);
  EXPECT_GE(kTrainImageTolerance, std::sqrt(13.0) * ulp_recon);
}

INSTANTIATE_TEST_SUITE_P(Latents, FastLayersGolden, ::testing::Values("64", "128", "256"));

}  // namespace
}  // namespace carnet::models
