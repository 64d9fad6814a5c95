// Closes the region opened by avx2_functions_begin.h or
// avx512_functions_begin.h.
#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif
