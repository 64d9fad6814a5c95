#include "losses/sharpness.h"

#include <torch/torch.h>

#include <cmath>
#include <cstdio>

#include "gtest/gtest.h"

namespace carnet::losses {
namespace {

// A separable Gaussian blur with replicate padding: what an image loss that
// regresses to the mean does to edges, in its simplest form.
at::Tensor GaussianBlur(const at::Tensor& images, double sigma) {
  const int radius = static_cast<int>(std::ceil(3 * sigma));
  at::Tensor taps = torch::arange(-radius, radius + 1, torch::kDouble);
  taps = (-(taps * taps) / (2 * sigma * sigma)).exp();
  taps = (taps / taps.sum()).to(images.dtype());
  const int64_t c = images.size(1);
  const at::Tensor kx = taps.view({1, 1, 1, -1}).repeat({c, 1, 1, 1});
  const at::Tensor ky = taps.view({1, 1, -1, 1}).repeat({c, 1, 1, 1});
  namespace F = torch::nn::functional;
  at::Tensor out = F::pad(images, F::PadFuncOptions({radius, radius, radius, radius}).mode(torch::kReplicate));
  out = F::conv2d(out, kx, F::Conv2dFuncOptions().groups(c));
  return F::conv2d(out, ky, F::Conv2dFuncOptions().groups(c));
}

// Frames with edges and texture at every scale: smoothed noise plus a bar.
at::Tensor TexturedImages() {
  torch::manual_seed(7);
  at::Tensor x = torch::rand({3, 2, 48, 40});
  x = 0.5 * x + 0.5 * GaussianBlur(torch::rand({3, 2, 48, 40}), 2.0);
  x.index_put_({torch::indexing::Slice(), torch::indexing::Slice(), torch::indexing::Slice(10, 20)}, 0.9);
  return x;
}

TEST(SharpnessRatio, IsExactlyOneForTheTargetItself) {
  const at::Tensor x = TexturedImages();
  auto ratio = SharpnessRatio(x, x);
  ASSERT_TRUE(ratio.ok()) << ratio.status();
  ASSERT_EQ(ratio->sizes(), (std::vector<int64_t>{3}));
  EXPECT_EQ(ratio->dtype(), torch::kDouble);
  EXPECT_TRUE(torch::equal(*ratio, torch::ones({3}, torch::kDouble)));
}

TEST(SharpnessRatio, AGaussianBlurScoresBelowItsOriginalAndMoreBlurLower) {
  const at::Tensor x = TexturedImages();
  double previous = 1.0;
  for (double sigma : {0.5, 1.0, 2.0}) {
    auto ratio = SharpnessRatio(GaussianBlur(x, sigma), x);
    ASSERT_TRUE(ratio.ok()) << ratio.status();
    std::printf("sigma %.1f: ratios %.4f %.4f %.4f\n", sigma, (*ratio)[0].item<double>(),
                (*ratio)[1].item<double>(), (*ratio)[2].item<double>());
    for (int64_t i = 0; i < 3; ++i) {
      EXPECT_LT((*ratio)[i].item<double>(), previous) << "image " << i << " sigma " << sigma;
    }
    previous = ratio->max().item<double>();
  }
  EXPECT_LT(previous, 0.6);  // sigma 2 removes most of the gradient energy
}

TEST(SharpnessRatio, AddedNoiseScoresAboveOneAndOffsetOrScaleChangeNothing) {
  const at::Tensor x = TexturedImages();
  torch::manual_seed(8);
  auto noisy = SharpnessRatio(x + 0.2 * torch::randn_like(x), x);
  ASSERT_TRUE(noisy.ok());
  EXPECT_GT(noisy->min().item<double>(), 1.0);
  // An offset changes the float32 differences only by rounding; a common
  // scale only through the epsilon.
  const at::Tensor blurred = GaussianBlur(x, 1.0);
  const at::Tensor base = SharpnessRatio(blurred, x).value();
  EXPECT_TRUE(torch::allclose(SharpnessRatio(blurred + 0.25, x).value(), base, 0, 1e-5));
  EXPECT_TRUE(torch::allclose(SharpnessRatio(0.5 * blurred, 0.5 * x).value(), base, 1e-4, 0));
}

TEST(SharpnessRatio, MeanGradientMagnitudeMatchesAHandComputation) {
  // One 1x1x2x3 image: only the pixels (0,0) and (0,1) have both neighbours:
  // (gx, gy) = (2, 4) and (-1, 1), so G = (sqrt(20) + sqrt(2)) / 2.
  const at::Tensor x = torch::tensor({1.0, 3.0, 2.0, 5.0, 4.0, 0.0}, torch::kFloat).view({1, 1, 2, 3});
  auto g = MeanGradientMagnitude(x);
  ASSERT_TRUE(g.ok()) << g.status();
  EXPECT_DOUBLE_EQ((*g)[0].item<double>(), (std::sqrt(20.0) + std::sqrt(2.0)) / 2);
  // A flat target and a flat reconstruction of it: 1, not 0/0.
  const at::Tensor flat = torch::full({2, 1, 4, 4}, 0.3);
  EXPECT_TRUE(torch::equal(SharpnessRatio(flat, flat).value(), torch::ones({2}, torch::kDouble)));
}

TEST(SharpnessRatio, BadInputsAreInvalidArgumentNamingTheShape) {
  const at::Tensor x = torch::rand({2, 1, 8, 8});
  auto shape = SharpnessRatio(x, torch::rand({2, 1, 8, 9}));
  ASSERT_FALSE(shape.ok());
  EXPECT_EQ(shape.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(shape.status().message().find("2x1x8x9"), std::string::npos) << shape.status();
  auto dims = SharpnessRatio(torch::rand({8, 8}), torch::rand({8, 8}));
  ASSERT_FALSE(dims.ok());
  EXPECT_NE(dims.status().message().find("(N,C,H,W)"), std::string::npos) << dims.status();
  auto small = MeanGradientMagnitude(torch::rand({2, 1, 1, 8}));
  ASSERT_FALSE(small.ok());
  EXPECT_NE(small.status().message().find("H, W >= 2"), std::string::npos) << small.status();
  auto integer = MeanGradientMagnitude(torch::ones({1, 1, 4, 4}, torch::kLong));
  ASSERT_FALSE(integer.ok());
  EXPECT_NE(integer.status().message().find("floating"), std::string::npos) << integer.status();
  EXPECT_FALSE(SharpnessRatio(at::Tensor(), x).ok());
}

}  // namespace
}  // namespace carnet::losses
