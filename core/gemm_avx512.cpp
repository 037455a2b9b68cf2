// AVX-512 micro-kernels: 12 x 32 register tile (24 zmm accumulators), masked column edges;
// B panels of the nt form packed with 16 x 16 in-register transposes.
#if defined(__x86_64__)
#pragma GCC target("avx512f,avx512vl,avx512dq,avx512bw,fma,avx2,avx,bmi2")
#include <immintrin.h>

#include "core/gemm_blocked.h"
#include "core/gemm_avx512_parts.h"

namespace {

// C (MR x nr) [+]= A (MR x kc) B (kc x nr); NV = vectors of 16 columns, nr <= 16 * NV, and
// nr == 16 * NV unless kEdge (then the columns past nr are masked off)
// (the unroll pragmas make gcc unroll before scalar replacement, so the accumulators live in
// registers instead of being stored to the stack every iteration)
template <ALayout L, int MR, int NV, bool kEdge>
void kernel_avx512(int nr, int kc, const float* a, int lda, const float* b, int b_rs, float* c,
                   int ldc, bool accumulate, const TileEpilogue* ep) {
    __mmask16 mask[NV];
    for (int v = 0; v < NV; ++v) mask[v] = first_lanes(nr - 16 * v);
    __m512 acc[MR][NV];
    #pragma GCC unroll 16
    for (int r = 0; r < MR; ++r)
        #pragma GCC unroll 4
        for (int v = 0; v < NV; ++v) acc[r][v] = _mm512_setzero_ps();
    // two k steps per loop iteration (measured: 4-7% on the rows-layout products, nothing on
    // the columns layout; four steps are slower)
    #pragma GCC unroll 2
    for (int p = 0; p < kc; ++p) {
        // columns of A: each p reads MR floats from a new row of the stored A, a line or two the
        // hardware prefetchers do not fetch ahead; ask for both ends of row p + 4 (measured
        // 5-10% on gemm_tn; a prefetch past the end of A is harmless)
        if (L == ALayout::columns) {
            _mm_prefetch(reinterpret_cast<const char*>(a + (p + 4) * lda), _MM_HINT_T0);
            _mm_prefetch(reinterpret_cast<const char*>(a + (p + 4) * lda + MR - 1), _MM_HINT_T0);
        }
        __m512 bv[NV];
        #pragma GCC unroll 4
        for (int v = 0; v < NV; ++v) {
            const float* bp = b + p * b_rs + 16 * v;
            bv[v] = kEdge ? _mm512_maskz_loadu_ps(mask[v], bp) : _mm512_loadu_ps(bp);
        }
        #pragma GCC unroll 16
        for (int r = 0; r < MR; ++r) {
            const __m512 av = _mm512_set1_ps(L == ALayout::rows ? a[r * lda + p] : a[p * lda + r]);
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
            if (ep) out = finish(*ep, r, v, mask[v], out);
            _mm512_mask_storeu_ps(cp, mask[v], out);
        }
}

// dispatch a row count mr <= MR to the kernel compiled for exactly mr rows
template <ALayout L, int MR, int NV, bool kEdge>
void run_rows(int mr, int nr, int kc, const float* a, int lda, const float* b, int b_rs,
              float* c, int ldc, bool accumulate, const TileEpilogue* ep) {
    if constexpr (MR > 1) {
        if (mr < MR)
            return run_rows<L, MR - 1, NV, kEdge>(mr, nr, kc, a, lda, b, b_rs, c, ldc, accumulate, ep);
    }
    kernel_avx512<L, MR, NV, kEdge>(nr, kc, a, lda, b, b_rs, c, ldc, accumulate, ep);
}

struct Avx512Kernel {
    static constexpr int MR = kGemmMrAvx512, NR = kGemmNrAvx512;
    static constexpr int MV = 16;   // rows of one gemv call: one vector

    template <ALayout L>
    static void run(int mr, int nr, int kc, const float* a, int lda, const float* b, int b_rs,
                    float* c, int ldc, bool accumulate, const TileEpilogue* ep) {
        // full panels load B unmasked; a narrow edge panel uses one vector of columns, not two
        if (nr == NR) run_rows<L, MR, 2, false>(mr, nr, kc, a, lda, b, b_rs, c, ldc, accumulate, ep);
        else if (nr > 16) run_rows<L, MR, 2, true>(mr, nr, kc, a, lda, b, b_rs, c, ldc, accumulate, ep);
        else if (nr == 16) run_rows<L, MR, 1, false>(mr, nr, kc, a, lda, b, b_rs, c, ldc, accumulate, ep);
        else run_rows<L, MR, 1, true>(mr, nr, kc, a, lda, b, b_rs, c, ldc, accumulate, ep);
    }

    // c (mr rows, stride ldc) [+]= A (mr x kc) b, b[p * b_rs]; rows of A as vector lanes (the
    // rows layout through 16 x 16 transposes), one multiply-add per p in increasing order
    template <ALayout L>
    static void gemv(int mr, int kc, const float* a, int lda, const float* b, int b_rs, float* c,
                     int ldc, bool accumulate) {
        const __mmask16 rows = first_lanes(mr);
        __m512 acc = _mm512_setzero_ps();
        if (L == ALayout::columns) {
            for (int p = 0; p < kc; ++p)
                acc = _mm512_fmadd_ps(_mm512_maskz_loadu_ps(rows, a + size_t(p) * lda),
                                      _mm512_set1_ps(b[size_t(p) * b_rs]), acc);
        } else {
            for (int p0 = 0; p0 < kc; p0 += 16) {
                const int cols = kc - p0 < 16 ? kc - p0 : 16;
                const __mmask16 mask = first_lanes(cols);
                __m512 r[16];
                #pragma GCC unroll 16
                for (int i = 0; i < 16; ++i)
                    r[i] = i < mr ? _mm512_maskz_loadu_ps(mask, a + size_t(i) * lda + p0)
                                  : _mm512_setzero_ps();
                transpose16(r);   // r[q] lane i = A(i, p0 + q)
                #pragma GCC unroll 16
                for (int q = 0; q < 16; ++q)
                    if (q < cols)
                        acc = _mm512_fmadd_ps(r[q], _mm512_set1_ps(b[size_t(p0 + q) * b_rs]), acc);
            }
        }
        alignas(64) float out[16];
        _mm512_store_ps(out, acc);
        for (int r = 0; r < mr; ++r) {
            float* cp = c + size_t(r) * ldc;
            *cp = accumulate ? *cp + out[r] : out[r];
        }
    }

    // dst (k x NR) = transpose of b's rows 0 .. nr - 1 (each k long, stride ldb), 16 x 16 blocks
    static void pack_b(const float* b, int ldb, int k, int nr, float* dst) {
        for (int j0 = 0; j0 < nr; j0 += 16) {
            const int rows = nr - j0 < 16 ? nr - j0 : 16;
            for (int p0 = 0; p0 < k; p0 += 16) {
                const int cols = k - p0 < 16 ? k - p0 : 16;
                const __mmask16 mask = first_lanes(cols);
                __m512 r[16];
                #pragma GCC unroll 16
                for (int i = 0; i < 16; ++i)
                    r[i] = i < rows ? _mm512_maskz_loadu_ps(mask, b + size_t(j0 + i) * ldb + p0)
                                    : _mm512_setzero_ps();
                transpose16(r);
                #pragma GCC unroll 16
                for (int i = 0; i < 16; ++i)
                    if (i < cols) _mm512_storeu_ps(dst + size_t(p0 + i) * NR + j0, r[i]);
            }
        }
    }
};

}  // namespace

void gemm_blocked_avx512(const GemmArgs& g) { gemm_blocked<Avx512Kernel>(g); }

#endif
