// The batch-norm loops for AVX2 CPUs; BestKernelVariant() picks them at run time. The
// pragma comes after every include, so only these loops (in their own
// namespace) get AVX2 instructions: no inline function shared with other
// translation units is compiled for AVX2.
#include <cstdint>

#include "models/batch_norm_kernel.h"
#include "models/batch_norm_kernel_variants.h"

#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2"))), apply_to = function)
#else
#pragma GCC target("avx2")
#endif
#define CARNET_KERNEL_NS avx2
#include "models/batch_norm_kernel_body.inc"
#if defined(__clang__)
#pragma clang attribute pop
#endif
