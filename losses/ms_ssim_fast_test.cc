// The fast implementation against the reference one (torch ops + autograd)
// on random inputs of several sizes, and its determinism. The reference runs
// in float64 there, so the bounds measure the fast float32 kernel's own
// rounding error: float32 cannot do much better on this function (the
// fixture's float32 gradient is 7.7e-6 of its scale from float64).
#include <ATen/Parallel.h>
#include <torch/types.h>
#include <torch/utils.h>

#include <cstdio>
#include <vector>

#include "gtest/gtest.h"
#include "losses/ms_ssim.h"
#include "losses/ms_ssim_kernel.h"

namespace carnet::losses {
namespace {

// Measured: values within 8e-7, gradients within 1.1e-5 of their scale.
constexpr double kValueTolerance = 2e-6;
constexpr double kGradientTolerance = 2e-5;  // max abs error / max abs gradient

struct Case {
  int64_t n, c, h, w;
  int levels;
};

struct Result {
  at::Tensor ms_ssim, ssim, grad_x, grad_y;
};

Result Evaluate(const at::Tensor& x, const at::Tensor& y, int levels,
                MsSsimImplementation implementation) {
  MsSsimOptions options;
  options.levels = levels;
  options.implementation = implementation;
  const at::Tensor xg = x.clone().requires_grad_(true);
  const at::Tensor yg = y.clone().requires_grad_(true);
  MsSsimLoss(xg, yg, options).backward();
  torch::NoGradGuard no_grad;
  return {MsSsim(x, y, options), Ssim(x, y, options), xg.grad(), yg.grad()};
}

double RelativeError(const at::Tensor& got, const at::Tensor& want) {
  const at::Tensor g = got.to(torch::kFloat64), w = want.to(torch::kFloat64);
  return (g - w).abs().max().item<double>() / w.abs().max().item<double>();
}

std::pair<at::Tensor, at::Tensor> RandomPair(const Case& c, uint64_t seed) {
  torch::manual_seed(seed);
  const at::Tensor x = torch::rand({c.n, c.c, c.h, c.w});
  // Correlated but noisy, like a reconstruction, with some saturated pixels.
  const at::Tensor y = (0.8 * x + 0.1 + 0.15 * torch::randn({c.n, c.c, c.h, c.w})).clamp(0, 1);
  return {x, y};
}

TEST(FastMsSsim, MatchesReferenceOnRandomInputs) {
  const std::vector<Case> cases = {{2, 2, 64, 64, 3},   {1, 1, 64, 64, 1}, {1, 1, 64, 64, 2},
                                   {1, 1, 161, 173, 5}, {1, 1, 173, 161, 4}, {1, 1, 256, 256, 5}};
  uint64_t seed = 10;
  for (const Case& c : cases) {
    SCOPED_TRACE(testing::Message() << c.n << "x" << c.c << "x" << c.h << "x" << c.w << " levels "
                                    << c.levels);
    const auto [x, y] = RandomPair(c, seed++);
    const Result fast = Evaluate(x, y, c.levels, MsSsimImplementation::kFast);
    const Result ref = Evaluate(x.to(torch::kFloat64), y.to(torch::kFloat64), c.levels,
                                MsSsimImplementation::kReference);
    const double ms_err = (fast.ms_ssim.to(torch::kFloat64) - ref.ms_ssim).abs().max().item<double>();
    const double ssim_err = (fast.ssim.to(torch::kFloat64) - ref.ssim).abs().max().item<double>();
    const double gx_err = RelativeError(fast.grad_x, ref.grad_x);
    const double gy_err = RelativeError(fast.grad_y, ref.grad_y);
    std::printf("%lldx%lld levels %d: ms_ssim %.4f err %.2e, ssim err %.2e, grad x %.2e y %.2e\n",
                static_cast<long long>(c.h), static_cast<long long>(c.w), c.levels,
                ref.ms_ssim[0].item<double>(), ms_err, ssim_err, gx_err, gy_err);
    EXPECT_LE(ms_err, kValueTolerance);
    EXPECT_LE(ssim_err, kValueTolerance);
    EXPECT_LE(gx_err, kGradientTolerance);
    EXPECT_LE(gy_err, kGradientTolerance);
  }
}

TEST(FastMsSsim, GradientOfOneInputAlone) {
  const auto [x, y] = RandomPair({2, 1, 64, 64, 3}, 20);
  MsSsimOptions options;
  options.levels = 3;
  options.implementation = MsSsimImplementation::kFast;
  const Result both = Evaluate(x, y, 3, MsSsimImplementation::kFast);
  const at::Tensor yg = y.clone().requires_grad_(true);
  MsSsimLoss(x, yg, options).backward();
  EXPECT_TRUE(torch::equal(yg.grad(), both.grad_y));
}

TEST(FastMsSsim, InstructionSetsAgree) {
  const std::vector<kernel::Isa> isas = RunnableKernelVariants();
  if (isas.size() < 2) GTEST_SKIP() << "only the baseline runs on this CPU, or CARNET_MAX_CPU_ISA caps it";
  const auto [x, y] = RandomPair({1, 1, 161, 173, 5}, 30);
  const at::Tensor t = torch::exp(-(torch::arange(11, torch::kFloat) - 5).pow(2) / 4.5);
  const at::Tensor g = (t / t.sum()).contiguous();
  const double weights[5] = {0.0448, 0.2856, 0.3001, 0.2363, 0.1333};
  kernel::KernelParams params;
  params.taps = g.data_ptr<float>();
  params.weights = weights;
  std::vector<float> scratch(kernel::ScratchFloats(params, 161, 173));
  std::vector<at::Tensor> gx, gy;
  std::vector<double> score;
  for (kernel::Isa isa : isas) {
    gx.push_back(torch::empty({161, 173}));
    gy.push_back(torch::empty({161, 173}));
    score.push_back(kernel::PlaneScore(params, x.data_ptr<float>(), y.data_ptr<float>(), 161, 173,
                                       gx.back().data_ptr<float>(), gy.back().data_ptr<float>(),
                                       scratch.data(), isa));
  }
  // Same IEEE operations per element (no contraction): bitwise equal to the baseline.
  for (size_t i = 1; i < isas.size(); ++i) {
    EXPECT_EQ(score[0], score[i]) << KernelVariantName(isas[i]);
    EXPECT_TRUE(torch::equal(gx[0], gx[i])) << KernelVariantName(isas[i]);
    EXPECT_TRUE(torch::equal(gy[0], gy[i])) << KernelVariantName(isas[i]);
  }
}

TEST(FastMsSsim, BitwiseEqualAcrossCallsAndThreadCounts) {
  const auto [x, y] = RandomPair({4, 2, 64, 64, 3}, 40);
  const int threads = at::get_num_threads();
  const Result first = Evaluate(x, y, 3, MsSsimImplementation::kFast);
  const Result second = Evaluate(x, y, 3, MsSsimImplementation::kFast);
  at::set_num_threads(1);
  const Result single = Evaluate(x, y, 3, MsSsimImplementation::kFast);
  at::set_num_threads(threads);
  for (const Result* other : {&second, &single}) {
    EXPECT_TRUE(torch::equal(first.ms_ssim, other->ms_ssim));
    EXPECT_TRUE(torch::equal(first.ssim, other->ssim));
    EXPECT_TRUE(torch::equal(first.grad_x, other->grad_x));
    EXPECT_TRUE(torch::equal(first.grad_y, other->grad_y));
  }
}

TEST(FastMsSsim, RejectsInputsItCannotTake) {
  const at::Tensor x = torch::rand({1, 1, 64, 64}, torch::kFloat64);
  MsSsimOptions options;
  options.levels = 3;
  options.implementation = MsSsimImplementation::kFast;
  EXPECT_THROW(MsSsim(x, x, options), c10::Error);
  options.implementation = MsSsimImplementation::kAuto;  // falls back to the reference
  EXPECT_NEAR(MsSsim(x, x, options).item<double>(), 1.0, 1e-12);
}

}  // namespace
}  // namespace carnet::losses
