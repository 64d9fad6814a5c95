// The kernel compiled once per instruction set (ms_ssim_kernel_body.inc).
#ifndef CARNET_LOSSES_MS_SSIM_KERNEL_VARIANTS_H_
#define CARNET_LOSSES_MS_SSIM_KERNEL_VARIANTS_H_

#include <cstddef>
#include <cstdint>

#include "losses/ms_ssim_kernel.h"

namespace carnet::losses::kernel {

// Floats of scratch one level sweep needs for rows of w.
inline size_t SweepScratchFloats(int window, int64_t w) {
  return static_cast<size_t>((4 * window + 9) * w + 10 * w);
}

#define CARNET_DECLARE_KERNEL_VARIANT(ns)                                                     \
  namespace ns {                                                                              \
  double PlaneScore(const KernelParams& params, const float* x, const float* y, int64_t h,   \
                    int64_t w, float* grad_x, float* grad_y, float* scratch);                 \
  }
CARNET_DECLARE_KERNEL_VARIANT(generic)
CARNET_DECLARE_KERNEL_VARIANT(avx2)
CARNET_DECLARE_KERNEL_VARIANT(avx512)
#undef CARNET_DECLARE_KERNEL_VARIANT

}  // namespace carnet::losses::kernel

#endif  // CARNET_LOSSES_MS_SSIM_KERNEL_VARIANTS_H_
