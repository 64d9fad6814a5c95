// As avx2_functions_begin.h, for AVX-512 (the F, BW, VL and DQ subsets that
// CpuIsa::kAvx512Core stands for; no FMA): the functions defined from here
// to target_functions_end.h get 512-bit vectors and masked tails. Not a
// normal header (no include guard): it opens a region.
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2,avx512f,avx512bw,avx512vl,avx512dq"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx2,avx512f,avx512bw,avx512vl,avx512dq")
#endif
