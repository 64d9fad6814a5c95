#include "losses/ms_ssim.h"

#include <torch/types.h>
#include <torch/utils.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "core/golden_tolerance.h"
#include "core/pt_file.h"
#include "gtest/gtest.h"

namespace carnet::losses {
namespace {

const char kFixture[] = "testdata/golden/ms_ssim.pt";

const std::vector<MsSsimImplementation> kImplementations = {MsSsimImplementation::kReference,
                                                            MsSsimImplementation::kAuto};

MsSsimOptions With(MsSsimImplementation implementation, int levels = 5) {
  MsSsimOptions options;
  options.implementation = implementation;
  options.levels = levels;
  return options;
}

double MaxAbs(const at::Tensor& t) { return t.abs().max().item<double>(); }

// d(MsSsimLoss)/dx and /dy.
std::pair<at::Tensor, at::Tensor> LossGrads(const at::Tensor& x, const at::Tensor& y,
                                            const MsSsimOptions& options) {
  const at::Tensor xg = x.clone().requires_grad_(true);
  const at::Tensor yg = y.clone().requires_grad_(true);
  MsSsimLoss(xg, yg, options).backward();
  return {xg.grad(), yg.grad()};
}

// The default (fast) implementation on the fixture. Values meet 1e-5. The
// gradient is held to 2e-5 of its scale, not 1e-6: float32 rounding alone
// puts the fixture's own gradient 7.7e-6 of its scale away from the same
// function computed in float64 (flat regions make the SSIM ratio's
// denominator about C2, which amplifies rounding), so only an op-for-op
// replica of the fixture's computation (the reference implementation, held
// to 1e-6 in ms_ssim_reference_test) can agree more closely. The fast
// kernel's own float32 rounding puts it 1.0e-5 from the fixture.
TEST(MsSsim, MatchesGoldenFixture) {
  auto dict = LoadTensorDict(kFixture);
  ASSERT_TRUE(dict.ok()) << dict.status();
  const at::Tensor a = dict->at("a"), b = dict->at("b");
  const at::Tensor golden_grad = dict->at("grad_b_of_loss");
  const MsSsimOptions options;
  const double value_err = MaxAbs(MsSsim(a, b, options) - dict->at("ms_ssim"));
  const double ssim_err = MaxAbs(Ssim(a, b, options) - dict->at("ssim"));
  const at::Tensor grad_b = LossGrads(a, b, options).second;
  const double grad_err = MaxAbs(grad_b - golden_grad) / MaxAbs(golden_grad);
  std::printf("default vs golden: ms_ssim %.2e, ssim %.2e, gradient %.2e of its scale\n",
              value_err, ssim_err, grad_err);
  EXPECT_LE(value_err, kEvalValue.bound);
  EXPECT_LE(ssim_err, kEvalValue.bound);
  EXPECT_LE(grad_err, kFusedGradient.bound);
}

TEST(MsSsim, MaxLevelsFollowTheShortestSide) {
  EXPECT_EQ(MaxLevelsFor(256, 256), 5);
  EXPECT_EQ(MaxLevelsFor(161, 300), 5);  // 161 > 160
  EXPECT_EQ(MaxLevelsFor(300, 160), 4);
  EXPECT_EQ(MaxLevelsFor(64, 64), 3);  // 64 > 40, not > 80
  EXPECT_EQ(MaxLevelsFor(128, 128), 4);
  EXPECT_EQ(MaxLevelsFor(11, 11), 1);
  EXPECT_EQ(MaxLevelsFor(10, 64), 0);
  EXPECT_EQ(MaxLevelsFor(64, 64, 7), 4);  // 64 > 6 * 8

  const at::Tensor x = torch::rand({1, 1, 64, 64});
  const absl::Status too_many = CheckMsSsimInputs(x, x, MsSsimOptions{});
  EXPECT_EQ(too_many.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(too_many.message().find("options.levels = 5"), std::string::npos) << too_many;
  EXPECT_NE(too_many.message().find("MaxLevelsFor gives 3"), std::string::npos) << too_many;
  EXPECT_THROW(MsSsim(x, x), c10::Error);
  EXPECT_TRUE(CheckMsSsimInputs(x, x, With(MsSsimImplementation::kAuto, 3)).ok());
  EXPECT_FALSE(CheckMsSsimInputs(x, x.view({1, 64, 64}), With(MsSsimImplementation::kAuto, 3)).ok());
}

TEST(MsSsim, ShorterPyramidsRenormaliseTheWeights) {
  const std::vector<double> five = MsSsimLevelWeights(5);
  EXPECT_EQ(five, std::vector<double>(kMsSsimWeights, kMsSsimWeights + 5));  // as published
  for (int levels = 1; levels < 5; ++levels) {
    const std::vector<double> w = MsSsimLevelWeights(levels);
    ASSERT_EQ(w.size(), levels);
    double sum = 0;
    for (double v : w) sum += v;
    EXPECT_NEAR(sum, 1.0, 1e-12);
    EXPECT_NEAR(w[0] / kMsSsimWeights[0], w[levels - 1] / kMsSsimWeights[levels - 1], 1e-12);
  }
}

TEST(MsSsim, IdenticalConstantAndBlackImagesScoreOneWithFiniteGradients) {
  torch::manual_seed(1);
  const at::Tensor noise = torch::rand({2, 2, 64, 64});
  const std::vector<at::Tensor> images = {noise, torch::full({2, 2, 64, 64}, 0.37),
                                          torch::zeros({2, 2, 64, 64})};
  for (MsSsimImplementation impl : kImplementations) {
    const MsSsimOptions options = With(impl, 3);
    for (const at::Tensor& image : images) {
      const at::Tensor value = MsSsim(image, image, options);
      EXPECT_LE(MaxAbs(value - 1), 1e-6) << value;
      EXPECT_LE(MaxAbs(Ssim(image, image, options) - 1), 1e-6);
      const auto [gx, gy] = LossGrads(image, image, options);
      EXPECT_TRUE(torch::isfinite(gx).all().item<bool>());
      EXPECT_TRUE(torch::isfinite(gy).all().item<bool>());
      EXPECT_LE(MaxAbs(gy), 1e-4);  // a maximum: the gradient (nearly) vanishes
    }
  }
}

TEST(MsSsim, NegativeStructureGivesZeroWithFiniteGradients) {
  // y = 1 - x is perfectly anti-correlated: cs < 0 at every level, so relu
  // makes every term 0 and the unguarded power would give 0 * inf = NaN.
  torch::manual_seed(2);
  const at::Tensor x = torch::rand({2, 1, 64, 64});
  const at::Tensor y = 1 - x;
  for (MsSsimImplementation impl : kImplementations) {
    const MsSsimOptions options = With(impl, 3);
    EXPECT_EQ(MaxAbs(MsSsim(x, y, options)), 0.0);
    const auto [gx, gy] = LossGrads(x, y, options);
    EXPECT_TRUE(torch::isfinite(gx).all().item<bool>());
    EXPECT_TRUE(torch::isfinite(gy).all().item<bool>());
  }
}

TEST(MsSsim, RisingNoiseGivesFallingScore) {
  torch::manual_seed(3);
  const at::Tensor clean = torch::rand({1, 1, 64, 64});
  const at::Tensor noise = torch::randn({1, 1, 64, 64});
  for (MsSsimImplementation impl : kImplementations) {
    const MsSsimOptions options = With(impl, 3);
    double previous_ms = 1.0, previous_ssim = 1.0;
    for (double sigma : {0.02, 0.05, 0.1, 0.2, 0.4}) {
      const at::Tensor noisy = (clean + sigma * noise).clamp(0, 1);
      const double ms = MsSsim(clean, noisy, options).item<double>();
      const double ssim = Ssim(clean, noisy, options).item<double>();
      EXPECT_LT(ms, previous_ms) << "sigma " << sigma;
      EXPECT_LT(ssim, previous_ssim) << "sigma " << sigma;
      previous_ms = ms;
      previous_ssim = ssim;
    }
    EXPECT_LT(previous_ms, 0.7);
  }
}

TEST(MsSsim, RepeatedCallsAreBitwiseEqual) {
  torch::manual_seed(4);
  const at::Tensor x = torch::rand({3, 2, 64, 64});
  const at::Tensor y = (x + 0.1 * torch::randn({3, 2, 64, 64})).clamp(0, 1);
  {  // the default implementation (the reference's determinism is torch's)
    const MsSsimOptions options = With(MsSsimImplementation::kAuto, 3);
    EXPECT_TRUE(torch::equal(MsSsim(x, y, options), MsSsim(x, y, options)));
    const auto [gx1, gy1] = LossGrads(x, y, options);
    const auto [gx2, gy2] = LossGrads(x, y, options);
    EXPECT_TRUE(torch::equal(gx1, gx2));
    EXPECT_TRUE(torch::equal(gy1, gy2));
  }
}

}  // namespace
}  // namespace carnet::losses
