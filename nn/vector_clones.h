// NN_VECTOR_CLONES: compile a hot elementwise loop for AVX-512, AVX2 and baseline x86-64, the
// version picked once when the program loads (gcc function multi-versioning, which needs the
// loader's ifunc support). The build has no fused multiply-add contraction
// (-ffp-contract=off), so every version gives the same bits. Elsewhere (other compilers, other
// CPUs, the constrained HIDI_EMBED build) it is empty and the loop is compiled once.
//
//   NN_VECTOR_CLONES void mish_forward(const float* x, float* y, int n) { ... }
#pragma once

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(HIDI_EMBED)
#define NN_VECTOR_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define NN_VECTOR_CLONES
#endif
