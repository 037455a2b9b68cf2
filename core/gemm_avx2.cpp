// AVX2 + FMA micro-kernels: 6 x 16 register tile (12 ymm accumulators), masked column edges;
// B panels of the nt form packed with 8 x 8 in-register transposes.
#if defined(__x86_64__)
#pragma GCC target("avx2,avx,fma")
#include <immintrin.h>

#include "core/gemm_blocked.h"

namespace {

// lanes [0, count) set (all bits of a lane), count clamped to [0, 8]
__m256i first_lanes(int count) {
    return _mm256_cmpgt_epi32(_mm256_set1_epi32(count), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
}

// the epilogue of vector v (columns 8 v ...) of row r of a tile, lanes in mask
inline __m256 finish(const TileEpilogue& ep, int r, int v, __m256i mask, __m256 out) {
    if (ep.row_bias) out = _mm256_add_ps(_mm256_set1_ps(ep.row_bias[r]), out);
    if (ep.col_bias) out = _mm256_add_ps(_mm256_maskload_ps(ep.col_bias + 8 * v, mask), out);
    // max(out, 0) is out > 0 ? out : 0, NaN and -0 included
    if (ep.relu) out = _mm256_max_ps(out, _mm256_setzero_ps());
    if (ep.gate) {
        const __m256 gate = _mm256_maskload_ps(ep.gate + size_t(r) * ep.ld_gate + 8 * v, mask);
        out = _mm256_and_ps(_mm256_cmp_ps(gate, _mm256_setzero_ps(), _CMP_GT_OQ), out);
    }
    if (ep.scale)
        out = _mm256_mul_ps(out, _mm256_maskload_ps(ep.scale + size_t(r) * ep.ld_scale + 8 * v, mask));
    return out;
}

// C (MR x nr) [+]= A (MR x kc) B (kc x nr); NV = vectors of 8 columns, nr <= 8 * NV, and
// nr == 8 * NV unless kEdge (then the columns past nr are masked off; masked loads are slow)
// (the unroll pragmas make gcc unroll before scalar replacement, so the accumulators live in
// registers instead of being stored to the stack every iteration)
template <ALayout L, int MR, int NV, bool kEdge>
void kernel_avx2(int nr, int kc, const float* a, int lda, const float* b, int b_rs, float* c,
                 int ldc, bool accumulate, const TileEpilogue* ep) {
    __m256i mask[NV];
    for (int v = 0; v < NV; ++v) mask[v] = first_lanes(nr - 8 * v);
    __m256 acc[MR][NV];
    #pragma GCC unroll 16
    for (int r = 0; r < MR; ++r)
        #pragma GCC unroll 4
        for (int v = 0; v < NV; ++v) acc[r][v] = _mm256_setzero_ps();
    for (int p = 0; p < kc; ++p) {
        __m256 bv[NV];
        #pragma GCC unroll 4
        for (int v = 0; v < NV; ++v) {
            const float* bp = b + p * b_rs + 8 * v;
            bv[v] = kEdge ? _mm256_maskload_ps(bp, mask[v]) : _mm256_loadu_ps(bp);
        }
        #pragma GCC unroll 16
        for (int r = 0; r < MR; ++r) {
            const __m256 av = _mm256_broadcast_ss(L == ALayout::rows ? a + r * lda + p : a + p * lda + r);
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
            if (kEdge) {
                if (accumulate) out = _mm256_add_ps(_mm256_maskload_ps(cp, mask[v]), out);
                if (ep) out = finish(*ep, r, v, mask[v], out);
                _mm256_maskstore_ps(cp, mask[v], out);
            } else {
                if (accumulate) out = _mm256_add_ps(_mm256_loadu_ps(cp), out);
                if (ep) out = finish(*ep, r, v, mask[v], out);
                _mm256_storeu_ps(cp, out);
            }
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
    kernel_avx2<L, MR, NV, kEdge>(nr, kc, a, lda, b, b_rs, c, ldc, accumulate, ep);
}

// r (8 rows of 8) becomes its transpose: r[i] lane j = old r[j] lane i
inline void transpose8(__m256 r[8]) {
    // interleave pairs of rows, then pairs of pairs: 4 x 4 blocks within each 128-bit lane
    const __m256 t0 = _mm256_unpacklo_ps(r[0], r[1]), t1 = _mm256_unpackhi_ps(r[0], r[1]);
    const __m256 t2 = _mm256_unpacklo_ps(r[2], r[3]), t3 = _mm256_unpackhi_ps(r[2], r[3]);
    const __m256 t4 = _mm256_unpacklo_ps(r[4], r[5]), t5 = _mm256_unpackhi_ps(r[4], r[5]);
    const __m256 t6 = _mm256_unpacklo_ps(r[6], r[7]), t7 = _mm256_unpackhi_ps(r[6], r[7]);
    const __m256 u0 = _mm256_shuffle_ps(t0, t2, 0x44), u1 = _mm256_shuffle_ps(t0, t2, 0xEE);
    const __m256 u2 = _mm256_shuffle_ps(t1, t3, 0x44), u3 = _mm256_shuffle_ps(t1, t3, 0xEE);
    const __m256 u4 = _mm256_shuffle_ps(t4, t6, 0x44), u5 = _mm256_shuffle_ps(t4, t6, 0xEE);
    const __m256 u6 = _mm256_shuffle_ps(t5, t7, 0x44), u7 = _mm256_shuffle_ps(t5, t7, 0xEE);
    // swap the upper 128-bit lanes of rows 0-3 with the lower lanes of rows 4-7
    r[0] = _mm256_permute2f128_ps(u0, u4, 0x20), r[4] = _mm256_permute2f128_ps(u0, u4, 0x31);
    r[1] = _mm256_permute2f128_ps(u1, u5, 0x20), r[5] = _mm256_permute2f128_ps(u1, u5, 0x31);
    r[2] = _mm256_permute2f128_ps(u2, u6, 0x20), r[6] = _mm256_permute2f128_ps(u2, u6, 0x31);
    r[3] = _mm256_permute2f128_ps(u3, u7, 0x20), r[7] = _mm256_permute2f128_ps(u3, u7, 0x31);
}

struct Avx2Kernel {
    static constexpr int MR = kGemmMrAvx2, NR = kGemmNrAvx2;
    static constexpr int MV = 8;   // rows of one gemv call: one vector

    template <ALayout L>
    static void run(int mr, int nr, int kc, const float* a, int lda, const float* b, int b_rs,
                    float* c, int ldc, bool accumulate, const TileEpilogue* ep) {
        // full panels load B unmasked; a narrow edge panel uses one vector of columns, not two
        if (nr == NR) run_rows<L, MR, 2, false>(mr, nr, kc, a, lda, b, b_rs, c, ldc, accumulate, ep);
        else if (nr > 8) run_rows<L, MR, 2, true>(mr, nr, kc, a, lda, b, b_rs, c, ldc, accumulate, ep);
        else if (nr == 8) run_rows<L, MR, 1, false>(mr, nr, kc, a, lda, b, b_rs, c, ldc, accumulate, ep);
        else run_rows<L, MR, 1, true>(mr, nr, kc, a, lda, b, b_rs, c, ldc, accumulate, ep);
    }

    // c (mr rows, stride ldc) [+]= A (mr x kc) b, b[p * b_rs]; rows of A as vector lanes (the
    // rows layout through 8 x 8 transposes), one multiply-add per p in increasing order
    template <ALayout L>
    static void gemv(int mr, int kc, const float* a, int lda, const float* b, int b_rs, float* c,
                     int ldc, bool accumulate) {
        const __m256i rows = first_lanes(mr);
        __m256 acc = _mm256_setzero_ps();
        if (L == ALayout::columns) {
            for (int p = 0; p < kc; ++p)
                acc = _mm256_fmadd_ps(_mm256_maskload_ps(a + size_t(p) * lda, rows),
                                      _mm256_broadcast_ss(b + size_t(p) * b_rs), acc);
        } else {
            for (int p0 = 0; p0 < kc; p0 += 8) {
                const int cols = kc - p0 < 8 ? kc - p0 : 8;
                const __m256i mask = first_lanes(cols);
                __m256 r[8];
                #pragma GCC unroll 8
                for (int i = 0; i < 8; ++i)
                    r[i] = i < mr ? _mm256_maskload_ps(a + size_t(i) * lda + p0, mask)
                                  : _mm256_setzero_ps();
                transpose8(r);   // r[q] lane i = A(i, p0 + q)
                #pragma GCC unroll 8
                for (int q = 0; q < 8; ++q)
                    if (q < cols)
                        acc = _mm256_fmadd_ps(r[q], _mm256_broadcast_ss(b + size_t(p0 + q) * b_rs), acc);
            }
        }
        alignas(32) float out[8];
        _mm256_store_ps(out, acc);
        for (int r = 0; r < mr; ++r) {
            float* cp = c + size_t(r) * ldc;
            *cp = accumulate ? *cp + out[r] : out[r];
        }
    }

    // dst (k x NR) = transpose of b's rows 0 .. nr - 1 (each k long, stride ldb), 8 x 8 blocks
    static void pack_b(const float* b, int ldb, int k, int nr, float* dst) {
        for (int j0 = 0; j0 < nr; j0 += 8) {
            const int rows = nr - j0 < 8 ? nr - j0 : 8;
            for (int p0 = 0; p0 < k; p0 += 8) {
                const int cols = k - p0 < 8 ? k - p0 : 8;
                const __m256i mask = first_lanes(cols);
                __m256 r[8];
                #pragma GCC unroll 8
                for (int i = 0; i < 8; ++i)
                    r[i] = i < rows ? _mm256_maskload_ps(b + size_t(j0 + i) * ldb + p0, mask)
                                    : _mm256_setzero_ps();
                transpose8(r);
                #pragma GCC unroll 8
                for (int i = 0; i < 8; ++i)
                    if (i < cols) _mm256_storeu_ps(dst + size_t(p0 + i) * NR + j0, r[i]);
            }
        }
    }
};

}  // namespace

void gemm_blocked_avx2(const GemmArgs& g) { gemm_blocked<Avx2Kernel>(g); }

#endif
