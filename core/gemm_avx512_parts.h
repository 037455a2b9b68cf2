// The AVX-512 pieces that both AVX-512-class kernel files (core/gemm_avx512.cpp,
// core/gemm_amx.cpp) use: lane masks, the epilogue of one vector of a tile, and the 16 x 16
// transpose (it brings core/gemm_blocked.h, for TileEpilogue). Include it after the file's
// target pragma, so it is compiled for the file's instruction set; everything here has internal
// linkage.
#pragma once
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

}  // namespace
