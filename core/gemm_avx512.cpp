// AVX-512 micro-kernels: 12 x 32 register tile (24 zmm accumulators), masked column edges.
#if defined(__x86_64__)
#pragma GCC target("avx512f,avx512vl,avx512dq,avx512bw,fma,avx2,avx,bmi2")
#include <immintrin.h>

#include "core/gemm_blocked.h"

namespace {

constexpr int PANEL = kGemmMrAvx512;   // rows of a packed A panel

// C (MR x nr) [+]= A (MR x kc) B (kc x nr); NV = vectors of 16 columns, nr <= 16 * NV
// (the unroll pragmas make gcc unroll before scalar replacement, so the accumulators live in
// registers instead of being stored to the stack every iteration)
template <int MR, int NV>
void kernel_avx512(int nr, int kc, const float* a, const float* b, int b_rs, float* c, int ldc,
                   bool accumulate) {
    __mmask16 mask[NV];
    for (int v = 0; v < NV; ++v) {
        const int cols = nr - 16 * v;
        mask[v] = cols >= 16 ? __mmask16(0xFFFF) : cols <= 0 ? __mmask16(0) : __mmask16((1u << cols) - 1);
    }
    __m512 acc[MR][NV];
    #pragma GCC unroll 16
    for (int r = 0; r < MR; ++r)
        #pragma GCC unroll 4
        for (int v = 0; v < NV; ++v) acc[r][v] = _mm512_setzero_ps();
    for (int p = 0; p < kc; ++p) {
        __m512 bv[NV];
        #pragma GCC unroll 4
        for (int v = 0; v < NV; ++v) bv[v] = _mm512_maskz_loadu_ps(mask[v], b + p * b_rs + 16 * v);
        #pragma GCC unroll 16
        for (int r = 0; r < MR; ++r) {
            const __m512 av = _mm512_set1_ps(a[p * PANEL + r]);
            #pragma GCC unroll 4
            for (int v = 0; v < NV; ++v) acc[r][v] = _mm512_fmadd_ps(av, bv[v], acc[r][v]);
        }
    }
    #pragma GCC unroll 16
    for (int r = 0; r < MR; ++r)
        #pragma GCC unroll 4
        for (int v = 0; v < NV; ++v) {
            float* cp = c + r * ldc + 16 * v;
            __m512 out = acc[r][v];
            if (accumulate) out = _mm512_add_ps(_mm512_maskz_loadu_ps(mask[v], cp), out);
            _mm512_mask_storeu_ps(cp, mask[v], out);
        }
}

// dispatch a row count mr <= MR to the kernel compiled for exactly mr rows
template <int MR, int NV>
void run_rows(int mr, int nr, int kc, const float* a, const float* b, int b_rs,
              float* c, int ldc, bool accumulate) {
    if constexpr (MR > 1) {
        if (mr < MR) return run_rows<MR - 1, NV>(mr, nr, kc, a, b, b_rs, c, ldc, accumulate);
    }
    kernel_avx512<MR, NV>(nr, kc, a, b, b_rs, c, ldc, accumulate);
}

struct Avx512Kernel {
    static constexpr int MR = kGemmMrAvx512, NR = kGemmNrAvx512;
    static void run(int mr, int nr, int kc, const float* a, const float* b, int b_rs,
                    float* c, int ldc, bool accumulate) {
        // a narrow edge panel uses one vector of columns instead of two
        if (nr > 16) run_rows<MR, 2>(mr, nr, kc, a, b, b_rs, c, ldc, accumulate);
        else run_rows<MR, 1>(mr, nr, kc, a, b, b_rs, c, ldc, accumulate);
    }
};

}  // namespace

void gemm_blocked_avx512(const GemmArgs& g) { gemm_blocked<Avx512Kernel>(g); }

#endif
