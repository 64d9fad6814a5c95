// The fast CPU kernel behind MsSsim: one image plane's MS-SSIM (or SSIM) and,
// on request, its gradient with respect to both planes, in one fused pass per
// pyramid level. Plain C++ on raw pointers (no torch), so it can be compiled
// for several instruction sets; ms_ssim_fast.cc runs it over a batch.
//
// Per level and output row: a vertical pass accumulates all five statistics
// (x, y, x^2, y^2, xy) over contiguous input rows, a horizontal pass filters
// them, the per-pixel SSIM terms and their derivatives follow, and the
// transposed filter scatters those derivatives back into a ring of rows, so
// the gradient of a level comes out in the same sweep as its value.
#ifndef CARNET_LOSSES_MS_SSIM_KERNEL_H_
#define CARNET_LOSSES_MS_SSIM_KERNEL_H_

#include <cstddef>
#include <cstdint>

#include "core/cpu_isa.h"

namespace carnet::losses::kernel {

struct KernelParams {
  int levels = 5;                  // 1..5
  int window = 11;                 // number of taps (odd)
  const float* taps = nullptr;     // the normalised Gaussian window
  float c1 = 1e-4f, c2 = 9e-4f;    // (0.01 L)^2, (0.03 L)^2
  const double* weights = nullptr; // one per level
  double pow_guard = 1e-6;         // level values below get no gradient
  // false: MS-SSIM = prod relu(v_l)^w_l (cs for l < levels-1, ssim last).
  // true: single-scale SSIM, level 0's mean SSIM map as it is (levels = 1).
  bool single_scale = false;
};

using Isa = KernelVariant;  // core/cpu_isa.h: BestKernelVariant() is the best this CPU runs

// Floats of scratch PlaneScore needs for an h x w plane.
size_t ScratchFloats(const KernelParams& params, int64_t h, int64_t w);

// The score of plane x against plane y (row-major h x w each). Where grad_x
// or grad_y is not null it receives d(score)/dx or d(score)/dy (h x w).
// The result depends only on the inputs: every `isa` gives bitwise the same
// (no threads inside, no FMA contraction, sums in a fixed order).
double PlaneScore(const KernelParams& params, const float* x, const float* y, int64_t h,
                  int64_t w, float* grad_x, float* grad_y, float* scratch, Isa isa = BestKernelVariant());

}  // namespace carnet::losses::kernel

#endif  // CARNET_LOSSES_MS_SSIM_KERNEL_H_
