// MS-SSIM and SSIM between image batches, and the MS-SSIM loss (SPEC 1.6).
//
// The function is the one of the widely used PyTorch package pytorch_msssim:
// a normalised Gaussian window (11 taps, sigma 1.5) applied separably with
// valid convolution per channel, C1 = (0.01 L)^2, C2 = (0.03 L)^2, relu(cs)
// for levels 0..n-2 and relu(ssim) for the last, avg_pool2d(2, stride 2,
// padding = size % 2, zeros counted) between levels, and
// MS-SSIM = prod_i value_i^w_i, averaged over channels.
//
// Guard: a level value v enters as v^w (exactly, also 0 for v <= 0), but its
// gradient is taken as 0 where v < kMsSsimPowGuard, so neither the forward
// nor the backward pass can produce NaN or Inf (v^(w-1) is infinite at 0).
//
// Two implementations compute this function: a straightforward one from
// torch ops (autograd), and a fast CPU one (fused separable filtering with an
// explicit backward pass, parallel over images, bitwise deterministic for a
// fixed thread count). kAuto picks the fast one for contiguous float32 CPU
// inputs.
#ifndef CARNET_LOSSES_MS_SSIM_H_
#define CARNET_LOSSES_MS_SSIM_H_

#include <cstdint>
#include <vector>

#include <ATen/core/Tensor.h>

#include "absl/status/status.h"

namespace carnet::losses {

// SPEC 1.6's level weights, finest level first.
inline constexpr double kMsSsimWeights[5] = {0.0448, 0.2856, 0.3001, 0.2363, 0.1333};

// Level values below this get no gradient (see the guard above).
inline constexpr double kMsSsimPowGuard = 1e-6;

enum class MsSsimImplementation {
  kAuto,       // kFast for float32 CPU inputs, else kReference
  kReference,  // torch ops + autograd
  kFast,       // the fused CPU kernel; inputs must be float32 on the CPU
};

struct MsSsimOptions {
  // Pyramid levels, 1..5. With fewer than 5 the first `levels` of SPEC's
  // weights are used, renormalised to sum 1 (as the common PyTorch
  // implementations do when given a shorter weight list). The shortest image
  // side must exceed (window - 1) * 2^(levels - 1): see MaxLevelsFor.
  int levels = 5;
  double data_range = 1.0;  // L in C1 = (0.01 L)^2, C2 = (0.03 L)^2
  int window = 11;          // Gaussian taps (odd)
  double sigma = 1.5;
  MsSsimImplementation implementation = MsSsimImplementation::kAuto;
};

// The weights used for `levels` levels (renormalised to sum 1).
std::vector<double> MsSsimLevelWeights(int levels);

// The most levels (<= 5) an image of this size allows: the largest n with
// min(height, width) > (window - 1) * 2^(n - 1). 256x256 allows 5, 64x64
// allows 3. 0 when even one level does not fit (side < window).
int MaxLevelsFor(int64_t height, int64_t width, int window = 11);

// OK when x, y and options can be used (same (N,C,H,W) shape, floating type,
// levels within 1..MaxLevelsFor, odd window, positive sigma and data range);
// otherwise InvalidArgument naming the field and value. The functions below
// throw (c10::Error) with the same message.
absl::Status CheckMsSsimInputs(const at::Tensor& x, const at::Tensor& y,
                               const MsSsimOptions& options);

// MS-SSIM per image, (N,C,H,W) -> (N), mean over channels. Differentiable in
// both inputs.
at::Tensor MsSsim(const at::Tensor& x, const at::Tensor& y, const MsSsimOptions& options = {});

// Single-scale SSIM per image (level 0's mean SSIM map, no relu), (N), mean
// over channels; `options.levels` is ignored. Differentiable in both inputs.
at::Tensor Ssim(const at::Tensor& x, const at::Tensor& y, const MsSsimOptions& options = {});

// 1 - mean over the batch of MsSsim(x, y): a 0-d tensor, differentiable in both.
at::Tensor MsSsimLoss(const at::Tensor& x, const at::Tensor& y, const MsSsimOptions& options = {});

}  // namespace carnet::losses

#endif  // CARNET_LOSSES_MS_SSIM_H_
