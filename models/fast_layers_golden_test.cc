// The fast layers (models/fast_layers.h) against the golden autoencoder
// fixtures. Eval mode must match them within the README's tolerances. Train
// mode (batch statistics over 2 images through 13 batch norms) is
// ill-conditioned in float32: the reference's own outputs lie 3e-5 to 1e-4
// from the same function computed in float64, above the 1e-5 tolerance, and
// a one-ulp change of the input moves them as much. There the fast path
// must be as close to the float64 value as the reference is (a real
// difference in the computation would be orders of magnitude further).
#include <torch/torch.h>

#include <cstdio>
#include <string>

#include "core/torch_runtime.h"
#include "gtest/gtest.h"
#include "models/autoencoder.h"
#include "models/fast_layers.h"
#include "models/golden_testing.h"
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

TEST_P(FastLayersGolden, TrainModeIsAsCloseToFloat64AsTheReference) {
  const std::string name = "ae_256_" + GetParam();
  const TensorDict golden = LoadGolden(name);
  const at::Tensor input = golden.at("input");
  Autoencoder exact = LoadAe(name, golden, /*fast=*/false);
  exact->to(at::kDouble);
  const Outputs truth = Forward(exact, input.to(at::kDouble), /*fast=*/false, /*train=*/true);
  Autoencoder fast = LoadAe(name, golden, /*fast=*/true);
  const Outputs got = Forward(fast, input, /*fast=*/true, /*train=*/true);

  const double ref_latent = MaxAbsDiff(golden.at("latent_train"), truth.latent);
  const double fast_latent = MaxAbsDiff(got.latent, truth.latent);
  const double ref_recon = MaxAbsDiff(golden.at("recon_train"), truth.recon);
  const double fast_recon = MaxAbsDiff(got.recon, truth.recon);
  std::printf("%s train mode, max |x - float64|: latent reference %.3g fast %.3g (fast - reference %.3g); "
              "recon reference %.3g fast %.3g\n",
              name.c_str(), ref_latent, fast_latent, MaxAbsDiff(got.latent, golden.at("latent_train")), ref_recon,
              fast_recon);
  EXPECT_LT(fast_latent, 2 * ref_latent + kLatentTolerance);
  EXPECT_LT(fast_recon, 2 * ref_recon + kImageTolerance);
  // The float64 value is itself the reference's function: it agrees with the
  // fixture far better than a real difference would (the two modes differ by
  // > 1e-3, autoencoder_test).
  EXPECT_LT(ref_latent, 20 * kLatentTolerance);
}

INSTANTIATE_TEST_SUITE_P(Latents, FastLayersGolden, ::testing::Values("64", "128", "256"));

}  // namespace
}  // namespace carnet::models
