// AVX-512 micro-kernels: 12 x 32 register tile (24 zmm accumulators), masked column edges;
// B panels of the nt form packed with 16 x 16 in-register transposes.
#if defined(__x86_64__)
#pragma GCC target("avx512f,avx512vl,avx512dq,avx512bw,fma,avx2,avx,bmi2")
#include <immintrin.h>

#include "core/gemm_blocked.h"

namespace {

// lanes [0, count) set, count clamped to [0, 16]
__mmask16 first_lanes(int count) {
    return count >= 16 ? __mmask16(0xFFFF) : count <= 0 ? __mmask16(0) : __mmask16((1u << count) - 1);
}

// the epilogue of vector v (columns 16 v ...) of row r of a tile, lanes in mask
inline __m512 finish(const TileEpilogue& ep, int r, int v, __mmask16 mask, __m512 out) {
    if (ep.row_bias) out = _mm512_add_ps(_mm512_set1_ps(ep.row_bias[r]), out);
    if (ep.col_bias) out = _mm512_add_ps(_mm512_maskz_loadu_ps(mask, ep.col_bias + 16 * v), out);
    // max(out, 0) is out > 0 ? out : 0, NaN and -0 included (the all-lanes masked form, as the
    // plain one trips gcc's uninitialised-value warning)
    if (ep.relu) out = _mm512_maskz_max_ps(__mmask16(0xFFFF), out, _mm512_setzero_ps());
    if (ep.gate) {
        const __m512 gate = _mm512_maskz_loadu_ps(mask, ep.gate + size_t(r) * ep.ld_gate + 16 * v);
        out = _mm512_maskz_mov_ps(_mm512_cmp_ps_mask(gate, _mm512_setzero_ps(), _CMP_GT_OQ), out);
    }
    if (ep.scale)
        out = _mm512_mul_ps(out, _mm512_maskz_loadu_ps(mask, ep.scale + size_t(r) * ep.ld_scale + 16 * v));
    return out;
}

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

// exchange bit S of the row index with bit S of the lane index: r[i] lane j <-> r[i ^ S] lane j ^ S
// for the pairs where bit S of i and of j differ
template <int S>
void exchange_bit(__m512 r[16]) {
    const __m512i lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
    const __mmask16 upper = _mm512_test_epi32_mask(lane, _mm512_set1_epi32(S));
    // lane j of the new row i (bit S clear): r[i] lane j, or r[i + S] lane j - S (index 16 + j - S)
    const __m512i from_low = _mm512_mask_add_epi32(lane, upper, lane, _mm512_set1_epi32(16 - S));
    // lane j of the new row i + S: r[i] lane j + S, or r[i + S] lane j (index 16 + j)
    const __m512i from_high = _mm512_mask_add_epi32(_mm512_add_epi32(lane, _mm512_set1_epi32(S)), upper,
                                                    lane, _mm512_set1_epi32(16));
    #pragma GCC unroll 16
    for (int i = 0; i < 16; ++i) {
        if (i & S) continue;
        const __m512 low = _mm512_permutex2var_ps(r[i], from_low, r[i + S]);
        const __m512 high = _mm512_permutex2var_ps(r[i], from_high, r[i + S]);
        r[i] = low;
        r[i + S] = high;
    }
}

// r (16 rows of 16) becomes its transpose: r[i] lane j = old r[j] lane i
void transpose16(__m512 r[16]) {
    exchange_bit<1>(r);
    exchange_bit<2>(r);
    exchange_bit<4>(r);
    exchange_bit<8>(r);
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
