#include "losses/sharpness.h"

#include <torch/torch.h>

#include <cmath>
#include <cstdio>

#include "gtest/gtest.h"

namespace carnet::losses {
namespace {

using torch::indexing::Slice;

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
  x.index_put_({Slice(), Slice(), Slice(10, 20)}, 0.9);
  return x;
}

// Smooth frames, as the simulator's are (flat sky and road, a few edges).
at::Tensor SmoothImages() {
  torch::manual_seed(9);
  at::Tensor x = GaussianBlur(torch::rand({3, 1, 48, 48}), 3.0);
  x.index_put_({Slice(), Slice(), Slice(20, 30), Slice(5, 25)}, 0.8);
  return x;
}

TEST(SharpnessRatio, IsExactlyOneForTheTargetItself) {
  const at::Tensor x = TexturedImages();
  for (const auto& ratio : {SharpnessRatio(x, x), GradientMagnitudeRatio(x, x)}) {
    ASSERT_TRUE(ratio.ok()) << ratio.status();
    ASSERT_EQ(ratio->sizes(), (std::vector<int64_t>{3}));
    EXPECT_EQ(ratio->dtype(), torch::kDouble);
    EXPECT_TRUE(torch::equal(*ratio, torch::ones({3}, torch::kDouble)));
  }
}

TEST(SharpnessRatio, AGaussianBlurScoresBelowItsOriginalAndMoreBlurLower) {
  for (const at::Tensor& x : {TexturedImages(), SmoothImages()}) {
    double previous = 1.0, previous_magnitude = 1.0;
    for (double sigma : {0.5, 1.0, 2.0}) {
      const at::Tensor blurred = GaussianBlur(x, sigma);
      const at::Tensor ratio = SharpnessRatio(blurred, x).value();
      const at::Tensor magnitude = GradientMagnitudeRatio(blurred, x).value();
      std::printf("sigma %.1f: sharpness %.4f %.4f %.4f, gradient magnitude ratio %.4f %.4f %.4f\n", sigma,
                  ratio[0].item<double>(), ratio[1].item<double>(), ratio[2].item<double>(),
                  magnitude[0].item<double>(), magnitude[1].item<double>(), magnitude[2].item<double>());
      EXPECT_GT(ratio.min().item<double>(), 0.0);
      EXPECT_LT(ratio.max().item<double>(), previous) << "sigma " << sigma;
      EXPECT_LT(magnitude.max().item<double>(), previous_magnitude) << "sigma " << sigma;
      previous = ratio.max().item<double>();
      previous_magnitude = magnitude.max().item<double>();
    }
    EXPECT_LT(previous, 0.6);  // sigma 2 removes most of the gradient energy
  }
}

// Noise and a decoder's pixel checkerboard carry gradient energy but none of
// the target's edges: the plain ratio counts them as sharpness, the
// sharpness ratio does not.
TEST(SharpnessRatio, ArtifactsUncorrelatedWithTheEdgesDoNotCountAsSharpness) {
  const at::Tensor x = SmoothImages();
  const at::Tensor blurred = GaussianBlur(x, 1.0);
  const at::Tensor ij = torch::arange(48).view({1, 1, -1, 1}) + torch::arange(48).view({1, 1, 1, -1});
  const at::Tensor checkerboard = 0.03 * (2 * (ij % 2).to(torch::kFloat) - 1);
  torch::manual_seed(8);
  const at::Tensor noise = 0.03 * torch::randn_like(x);
  const at::Tensor base = SharpnessRatio(blurred, x).value();
  for (const at::Tensor& artifact : {checkerboard.expand_as(x), noise}) {
    const at::Tensor with = blurred + artifact;
    const at::Tensor magnitude = GradientMagnitudeRatio(with, x).value();
    const at::Tensor ratio = SharpnessRatio(with, x).value();
    std::printf("blurred (sigma 1) + artifact: gradient magnitude ratio %.3f, sharpness %.4f (without %.4f)\n",
                magnitude.min().item<double>(), ratio[0].item<double>(), base[0].item<double>());
    EXPECT_GT(magnitude.min().item<double>(), 1.5);  // "sharper than the target"
    EXPECT_LT((ratio - base).abs().max().item<double>(), 0.05);
  }
}

TEST(SharpnessRatio, OffsetAndScaleChangeNothingButContrastDoes) {
  const at::Tensor x = TexturedImages();
  const at::Tensor blurred = GaussianBlur(x, 1.0);
  const at::Tensor base = SharpnessRatio(blurred, x).value();
  // An offset changes the float32 differences only by rounding.
  EXPECT_TRUE(torch::allclose(SharpnessRatio(blurred + 0.25, x).value(), base, 0, 1e-5));
  EXPECT_TRUE(torch::allclose(SharpnessRatio(0.5 * blurred, 0.5 * x).value(), base, 1e-9, 0));
  // Half the contrast keeps half the edge energy in place.
  EXPECT_TRUE(torch::allclose(SharpnessRatio(0.5 * x, x).value(), torch::full({3}, 0.5, torch::kDouble), 1e-9, 0));
}

TEST(SharpnessRatio, MatchesAHandComputation) {
  // 1x1x2x3 images: only the pixels (0,0) and (0,1) have both neighbours.
  // y: (gx, gy) = (2, 4) and (-1, 1); x: (1, 1) and (0, -2).
  const at::Tensor y = torch::tensor({1.0, 3.0, 2.0, 5.0, 4.0, 0.0}, torch::kFloat).view({1, 1, 2, 3});
  const at::Tensor x = torch::tensor({0.0, 1.0, 1.0, 1.0, -1.0, 0.0}, torch::kFloat).view({1, 1, 2, 3});
  EXPECT_DOUBLE_EQ(MeanGradientMagnitude(y).value()[0].item<double>(), (std::sqrt(20.0) + std::sqrt(2.0)) / 2);
  // <grad x, grad y> = (2 + 4) + (0 - 2) = 4 over |grad y|^2 = 20 + 2 (the halves of both means cancel).
  EXPECT_NEAR(SharpnessRatio(x, y).value()[0].item<double>(), 4.0 / 22.0, 1e-12);
  EXPECT_NEAR(GradientMagnitudeRatio(x, y).value()[0].item<double>(),
              (std::sqrt(2.0) + 2.0) / (std::sqrt(20.0) + std::sqrt(2.0)), 1e-12);
  // A flat target and a flat reconstruction of it: 1, not 0/0.
  const at::Tensor flat = torch::full({2, 1, 4, 4}, 0.3);
  EXPECT_TRUE(torch::equal(SharpnessRatio(flat, flat).value(), torch::ones({2}, torch::kDouble)));
  EXPECT_TRUE(torch::equal(GradientMagnitudeRatio(flat, flat).value(), torch::ones({2}, torch::kDouble)));
}

TEST(SharpnessRatio, BadInputsAreInvalidArgumentNamingTheShape) {
  const at::Tensor x = torch::rand({2, 1, 8, 8});
  for (const auto& shape : {SharpnessRatio(x, torch::rand({2, 1, 8, 9})),
                            GradientMagnitudeRatio(x, torch::rand({2, 1, 8, 9}))}) {
    ASSERT_FALSE(shape.ok());
    EXPECT_EQ(shape.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(shape.status().message().find("2x1x8x9"), std::string::npos) << shape.status();
  }
  auto dims = SharpnessRatio(torch::rand({8, 8}), torch::rand({8, 8}));
  ASSERT_FALSE(dims.ok());
  EXPECT_NE(dims.status().message().find("(N,C,H,W)"), std::string::npos) << dims.status();
  auto small = MeanGradientMagnitude(torch::rand({2, 1, 1, 8}));
  ASSERT_FALSE(small.ok());
  EXPECT_NE(small.status().message().find("H, W >= 2"), std::string::npos) << small.status();
  auto integer = SharpnessRatio(torch::ones({1, 1, 4, 4}, torch::kLong), torch::ones({1, 1, 4, 4}, torch::kLong));
  ASSERT_FALSE(integer.ok());
  EXPECT_NE(integer.status().message().find("floating"), std::string::npos) << integer.status();
  EXPECT_FALSE(SharpnessRatio(at::Tensor(), x).ok());
}

}  // namespace
}  // namespace carnet::losses
