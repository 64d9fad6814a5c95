// Included after every other include of a kernel variant file, before the
// variant's body: the functions defined from here to target_functions_end.h
// are compiled for AVX2 (no FMA). Not a normal header (no include guard):
// it opens a region, and only function definitions belong inside it, so no
// inline function shared with other translation units gets AVX2 code.
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx2")
#endif
