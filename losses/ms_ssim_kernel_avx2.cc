// The kernel for AVX2 CPUs; BestKernelVariant() picks it at run time. The
// AVX2 region (core/avx2_functions_begin.h) opens after every include, so
// only the kernel's own functions (all in their own namespace) get these
// instructions: no inline function shared with other translation units is
// compiled for AVX2.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "losses/ms_ssim_kernel.h"
#include "losses/ms_ssim_kernel_variants.h"

#include "core/avx2_functions_begin.h"  // after every other include
#define CARNET_KERNEL_NS avx2
#include "losses/ms_ssim_kernel_body.inc"
#include "core/target_functions_end.h"
