// The kernel for AVX2 CPUs; BestKernelVariant() picks it at run time. The pragma
// comes after every include, so only the kernel's own functions (all in
// their own namespace) get these instructions: no inline function shared
// with other translation units is compiled for AVX2.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "losses/ms_ssim_kernel.h"
#include "losses/ms_ssim_kernel_variants.h"

#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2"))), apply_to = function)
#else
#pragma GCC target("avx2")
#endif
#define CARNET_KERNEL_NS avx2
#include "losses/ms_ssim_kernel_body.inc"
#if defined(__clang__)
#pragma clang attribute pop
#endif
