#include "losses/ms_ssim_kernel.h"

#include "core/cpu_isa.h"
#include "losses/ms_ssim_kernel_variants.h"

namespace carnet::losses::kernel {

size_t ScratchFloats(const KernelParams& params, int64_t h, int64_t w) {
  // Levels 1.. of both pyramids and of both gradients, plus one level sweep.
  size_t coarse = 0;
  for (int64_t l = 1, lh = h, lw = w; l < params.levels; ++l) {
    lh = (lh + 1) / 2;
    lw = (lw + 1) / 2;
    coarse += static_cast<size_t>(lh * lw);
  }
  return 4 * coarse + SweepScratchFloats(params.window, w);
}

double PlaneScore(const KernelParams& params, const float* x, const float* y, int64_t h,
                  int64_t w, float* grad_x, float* grad_y, float* scratch, Isa isa) {
  switch (isa) {
    case Isa::kAvx512: return avx512::PlaneScore(params, x, y, h, w, grad_x, grad_y, scratch);
    case Isa::kAvx2: return avx2::PlaneScore(params, x, y, h, w, grad_x, grad_y, scratch);
    case Isa::kGeneric: break;
  }
  return generic::PlaneScore(params, x, y, h, w, grad_x, grad_y, scratch);
}

}  // namespace carnet::losses::kernel
