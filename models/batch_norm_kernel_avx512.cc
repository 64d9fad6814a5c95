// The batch-norm loops for AVX-512 CPUs; BestKernelVariant() picks them at
// run time. As batch_norm_kernel_avx2.cc: the region opens after every
// include, so only these loops get AVX-512 instructions.
#include <cstdint>

#include "models/batch_norm_kernel.h"
#include "models/batch_norm_kernel_variants.h"

#include "core/avx512_functions_begin.h"  // after every other include
#define CARNET_KERNEL_NS avx512
#include "models/batch_norm_kernel_body.inc"
#include "core/target_functions_end.h"
