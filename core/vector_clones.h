// VECTOR_CLONES: compile a hot loop for x86-64-v4 (AVX-512), x86-64-v3 (AVX2 + FMA) and baseline
// x86-64, the version picked once when the program loads (gcc function multi-versioning).
// INLINE_KERNEL: a helper forced inline into its caller, so it is compiled into each of the
// caller's versions.
//
// The build has no fused multiply-add contraction (-ffp-contract=off), and cloned loops only
// vectorise independent elements (never reassociate a sum; an explicit std::fma is one
// instruction on v3/v4 and glibc's exact software fma on baseline CPUs), so every version gives
// the same bits. In the constrained build (HIDI_EMBED: no load-time dispatch wanted), with other
// compilers and on other CPUs the clones are off and the plain loop is compiled once.
//
//   VECTOR_CLONES void mish_forward(const float* x, float* y, int n) { ... }
#pragma once

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(HIDI_EMBED)
#define VECTOR_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define VECTOR_CLONES
#endif
#define INLINE_KERNEL __attribute__((always_inline)) inline
