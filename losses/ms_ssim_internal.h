// Pieces shared by the MS-SSIM implementations; not part of the API.
#ifndef CARNET_LOSSES_MS_SSIM_INTERNAL_H_
#define CARNET_LOSSES_MS_SSIM_INTERNAL_H_

#include <ATen/core/Tensor.h>

#include "losses/ms_ssim.h"

namespace carnet::losses::internal {

// The normalised Gaussian window, float32 (window), computed in float32 the
// way pytorch_msssim does (so the taps are bitwise the reference's).
at::Tensor GaussianTaps(int window, double sigma);

// MS-SSIM (N) and single-scale SSIM (N) from torch ops, autograd-differentiable.
at::Tensor ReferenceMsSsim(const at::Tensor& x, const at::Tensor& y, const MsSsimOptions& options);
at::Tensor ReferenceSsim(const at::Tensor& x, const at::Tensor& y, const MsSsimOptions& options);

// The same functions from the fused CPU kernel (ms_ssim_fast.cc); they need
// float32 CPU inputs (FastApplies).
bool FastApplies(const at::Tensor& x, const at::Tensor& y);
at::Tensor FastMsSsim(const at::Tensor& x, const at::Tensor& y, const MsSsimOptions& options);
at::Tensor FastSsim(const at::Tensor& x, const at::Tensor& y, const MsSsimOptions& options);

}  // namespace carnet::losses::internal

#endif  // CARNET_LOSSES_MS_SSIM_INTERNAL_H_
