// The batch-norm loops for AVX2 CPUs; BestKernelVariant() picks them at run
// time. The AVX2 region (core/avx2_functions_begin.h) opens after every
// include, so only these loops (in their own namespace) get AVX2
// instructions: no inline function shared with other translation units is
// compiled for AVX2.
#include <cstdint>

#include "models/batch_norm_kernel.h"
#include "models/batch_norm_kernel_variants.h"

#include "core/avx2_functions_begin.h"  // after every other include
#define CARNET_KERNEL_NS avx2
#include "models/batch_norm_kernel_body.inc"
#include "core/target_functions_end.h"
