// The kernel for AVX-512 CPUs; BestKernelVariant() picks it at run time. As
// ms_ssim_kernel_avx2.cc: the region opens after every include, so only the
// kernel's own functions get these instructions. Same IEEE operations in
// the same order as the other variants (no contraction), so the same bits.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "losses/ms_ssim_kernel.h"
#include "losses/ms_ssim_kernel_variants.h"

#include "core/avx512_functions_begin.h"  // after every other include
#define CARNET_KERNEL_NS avx512
#include "losses/ms_ssim_kernel_body.inc"
#include "core/target_functions_end.h"
