// AVX2 + FMA micro-kernels: 6 x 16 register tile (12 ymm accumulators), masked column edges.
#if defined(__x86_64__)
#pragma GCC target("avx2,avx,fma")
#include <immintrin.h>

#include "core/gemm_blocked.h"

namespace {

constexpr int PANEL = kGemmMrAvx2;   // rows of a packed A panel

// C (MR x nr) [+]= A (MR x kc) B (kc x nr); NV = vectors of 8 columns, nr <= 8 * NV
// (the unroll pragmas make gcc unroll before scalar replacement, so the accumulators live in
// registers instead of being stored to the stack every iteration)
template <int MR, int NV>
void kernel_avx2(int nr, int kc, const float* a, const float* b, int b_rs, float* c, int ldc,
                 bool accumulate) {
    __m256i mask[NV];
    const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    for (int v = 0; v < NV; ++v) mask[v] = _mm256_cmpgt_epi32(_mm256_set1_epi32(nr - 8 * v), lane);
    __m256 acc[MR][NV];
    #pragma GCC unroll 16
    for (int r = 0; r < MR; ++r)
        #pragma GCC unroll 4
        for (int v = 0; v < NV; ++v) acc[r][v] = _mm256_setzero_ps();
    for (int p = 0; p < kc; ++p) {
        __m256 bv[NV];
        #pragma GCC unroll 4
        for (int v = 0; v < NV; ++v) bv[v] = _mm256_maskload_ps(b + p * b_rs + 8 * v, mask[v]);
        #pragma GCC unroll 16
        for (int r = 0; r < MR; ++r) {
            const __m256 av = _mm256_broadcast_ss(a + p * PANEL + r);
            #pragma GCC unroll 4
            for (int v = 0; v < NV; ++v) acc[r][v] = _mm256_fmadd_ps(av, bv[v], acc[r][v]);
        }
    }
    #pragma GCC unroll 16
    for (int r = 0; r < MR; ++r)
        #pragma GCC unroll 4
        for (int v = 0; v < NV; ++v) {
            float* cp = c + r * ldc + 8 * v;
            __m256 out = acc[r][v];
            if (accumulate) out = _mm256_add_ps(_mm256_maskload_ps(cp, mask[v]), out);
            _mm256_maskstore_ps(cp, mask[v], out);
        }
}

// dispatch a row count mr <= MR to the kernel compiled for exactly mr rows
template <int MR, int NV>
void run_rows(int mr, int nr, int kc, const float* a, const float* b, int b_rs,
              float* c, int ldc, bool accumulate) {
    if constexpr (MR > 1) {
        if (mr < MR) return run_rows<MR - 1, NV>(mr, nr, kc, a, b, b_rs, c, ldc, accumulate);
    }
    kernel_avx2<MR, NV>(nr, kc, a, b, b_rs, c, ldc, accumulate);
}

struct Avx2Kernel {
    static constexpr int MR = kGemmMrAvx2, NR = kGemmNrAvx2;
    static void run(int mr, int nr, int kc, const float* a, const float* b, int b_rs,
                    float* c, int ldc, bool accumulate) {
        if (nr > 8) run_rows<MR, 2>(mr, nr, kc, a, b, b_rs, c, ldc, accumulate);
        else run_rows<MR, 1>(mr, nr, kc, a, b, b_rs, c, ldc, accumulate);
    }
};

}  // namespace

void gemm_blocked_avx2(const GemmArgs& g) { gemm_blocked<Avx2Kernel>(g); }

#endif
