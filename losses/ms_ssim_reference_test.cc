// The reference implementation reproduces the fixture's computation op for
// op (pytorch_msssim's sequence of torch ops), so it meets the golden
// README's tolerances for values (1e-5) and gradients (1e-5 of the scale,
// the README's bound, not a measurement: the convolutions' summation order
// follows the CPU's instruction set, 3.9e-6 of the scale between two
// machines, 4.4e-6 on fixtures of another seed under the AVX and SSE4.1 caps).
#include <torch/types.h>

#include <cstdio>

#include "core/golden_tolerance.h"
#include "core/pt_file.h"
#include "gtest/gtest.h"
#include "losses/ms_ssim.h"

namespace carnet::losses {
namespace {

double MaxAbs(const at::Tensor& t) { return t.abs().max().item<double>(); }

TEST(ReferenceMsSsim, MatchesGoldenFixture) {
  auto dict = LoadTensorDict("testdata/golden/ms_ssim.pt");
  ASSERT_TRUE(dict.ok()) << dict.status();
  MsSsimOptions options;
  options.implementation = MsSsimImplementation::kReference;
  const at::Tensor a = dict->at("a");
  const at::Tensor b = dict->at("b").clone().requires_grad_(true);
  const at::Tensor ms_ssim = MsSsim(a, b, options);
  (1 - ms_ssim.mean()).backward();
  const at::Tensor golden_grad = dict->at("grad_b_of_loss");
  const double value_err = MaxAbs(ms_ssim.detach() - dict->at("ms_ssim"));
  const double ssim_err = MaxAbs(Ssim(a, b.detach(), options) - dict->at("ssim"));
  const double grad_err = MaxAbs(b.grad() - golden_grad) / MaxAbs(golden_grad);
  std::printf("reference vs golden: ms_ssim %.2e, ssim %.2e, gradient %.2e of its scale\n",
              value_err, ssim_err, grad_err);
  EXPECT_LE(value_err, kEvalValue.bound);
  EXPECT_LE(ssim_err, kEvalValue.bound);
  EXPECT_LE(grad_err, kGradient.bound);
}

}  // namespace
}  // namespace carnet::losses
