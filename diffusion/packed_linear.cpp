#include "diffusion/packed_linear.h"

#include <cstddef>
#include <cstring>

#include "core/gemm.h"

#if defined(__x86_64__) && defined(__GNUC__)
#define PACKED_LINEAR_AVX512 1
#include <immintrin.h>
#endif

namespace {

// the batch-1 kernel's limit: gemm sums up to this many terms as one chain from zero, more in
// several blocks, which that kernel does not reproduce
constexpr int kOneBlockMaxIn = kGemmKBlockMax;

// dst (cols x ldd) = transpose of src (rows x lds) restricted to rows x cols, plain loops
void transpose_scalar(const float* src, int lds, int rows, int cols, float* dst, int ldd) {
    for (int i = 0; i < rows; ++i)
        for (int p = 0; p < cols; ++p) dst[size_t(p) * ldd + i] = src[size_t(i) * lds + p];
}

#ifdef PACKED_LINEAR_AVX512
#define AVX512_TARGET __attribute__((target("avx512f")))

bool cpu_has_avx512() {
    static const bool has = [] {
        __builtin_cpu_init();
        return bool(__builtin_cpu_supports("avx512f"));
    }();
    return has;
}

// whether gemm computes y's one row (1 x out x in) with the AVX-512 family, as the kernel below does
bool gemm_row_is_avx512(int in, int out) { return std::strcmp(gemm_kernel_name_for(1, out, in), "avx512") == 0; }

// lanes [0, count) set, count in [1, 16]
AVX512_TARGET __mmask16 first_lanes(int count) {
    return count >= 16 ? __mmask16(0xFFFF) : __mmask16((1u << count) - 1);
}

// y[0, count) = b + x Wt[:, 0, count) with 16 (NV - 1) < count <= 16 NV: per output one fused
// multiply-add chain over p in increasing order from zero, then the bias added (what the
// AVX-512 gemm computes for one row in one k block)
template <int NV>
AVX512_TARGET void gemv_block(const float* x, const float* wt, int ldw, const float* b, int in,
                              int count, float* y) {
    const __mmask16 last = first_lanes(count - 16 * (NV - 1));
    __m512 acc[NV];
    #pragma GCC unroll 16
    for (int v = 0; v < NV; ++v) acc[v] = _mm512_setzero_ps();
    for (int p = 0; p < in; ++p) {
        const __m512 xp = _mm512_set1_ps(x[p]);
        const float* w = wt + size_t(p) * ldw;
        #pragma GCC unroll 16
        for (int v = 0; v + 1 < NV; ++v) acc[v] = _mm512_fmadd_ps(xp, _mm512_loadu_ps(w + 16 * v), acc[v]);
        acc[NV - 1] = _mm512_fmadd_ps(xp, _mm512_maskz_loadu_ps(last, w + 16 * (NV - 1)), acc[NV - 1]);
    }
    #pragma GCC unroll 16
    for (int v = 0; v + 1 < NV; ++v)
        _mm512_storeu_ps(y + 16 * v, _mm512_add_ps(_mm512_loadu_ps(b + 16 * v), acc[v]));
    const __m512 b_last = _mm512_maskz_loadu_ps(last, b + 16 * (NV - 1));
    _mm512_mask_storeu_ps(y + 16 * (NV - 1), last, _mm512_add_ps(b_last, acc[NV - 1]));
}

// gemv_block for nv <= NV vectors, compiled for exactly nv
template <int NV>
AVX512_TARGET void gemv_vectors(int nv, const float* x, const float* wt, int ldw, const float* b,
                                int in, int count, float* y) {
    if constexpr (NV > 1) {
        if (nv < NV) return gemv_vectors<NV - 1>(nv, x, wt, ldw, b, in, count, y);
    }
    gemv_block<NV>(x, wt, ldw, b, in, count, y);
}

// y (out) = x (in) Wt + b, in passes of up to 16 vectors (256 outputs)
void gemv_avx512(const float* x, const float* wt, int ldw, const float* b, int in, int out, float* y) {
    constexpr int kPassOutputs = 16 * 16;
    for (int j0 = 0; j0 < out; j0 += kPassOutputs) {
        const int count = out - j0 < kPassOutputs ? out - j0 : kPassOutputs;
        gemv_vectors<16>((count + 15) / 16, x, wt + j0, ldw, b + j0, in, count, y + j0);
    }
}

// dst (16 x ldd) = transpose of the 16 x 16 block of src (row stride lds). (The zero-masking
// forms with every lane kept are the plain instructions; the unmasked intrinsics pass an
// undefined operand that gcc 12 reports as uninitialized.)
AVX512_TARGET void transpose16(const float* src, int lds, float* dst, int ldd) {
    const __mmask16 all = 0xFFFF;
    __m512 r[16], t[16];
    #pragma GCC unroll 16
    for (int i = 0; i < 16; ++i) r[i] = _mm512_loadu_ps(src + size_t(i) * lds);
    // pairs of rows interleaved, then quadruples: r[4q + c] holds, in each 128-bit lane L, column
    // 4L + c of rows 4q .. 4q + 3
    #pragma GCC unroll 8
    for (int i = 0; i < 16; i += 2) {
        t[i] = _mm512_maskz_unpacklo_ps(all, r[i], r[i + 1]);
        t[i + 1] = _mm512_maskz_unpackhi_ps(all, r[i], r[i + 1]);
    }
    #pragma GCC unroll 4
    for (int q = 0; q < 16; q += 4) {
        r[q] = _mm512_maskz_shuffle_ps(all, t[q], t[q + 2], _MM_SHUFFLE(1, 0, 1, 0));
        r[q + 1] = _mm512_maskz_shuffle_ps(all, t[q], t[q + 2], _MM_SHUFFLE(3, 2, 3, 2));
        r[q + 2] = _mm512_maskz_shuffle_ps(all, t[q + 1], t[q + 3], _MM_SHUFFLE(1, 0, 1, 0));
        r[q + 3] = _mm512_maskz_shuffle_ps(all, t[q + 1], t[q + 3], _MM_SHUFFLE(3, 2, 3, 2));
    }
    // then the 128-bit lanes: even lanes of quadruples 0 and 1 (and 2 and 3), then odd ones
    #pragma GCC unroll 4
    for (int c = 0; c < 4; ++c) {
        t[c] = _mm512_maskz_shuffle_f32x4(all, r[c], r[4 + c], 0x88);
        t[4 + c] = _mm512_maskz_shuffle_f32x4(all, r[c], r[4 + c], 0xdd);
        t[8 + c] = _mm512_maskz_shuffle_f32x4(all, r[8 + c], r[12 + c], 0x88);
        t[12 + c] = _mm512_maskz_shuffle_f32x4(all, r[8 + c], r[12 + c], 0xdd);
    }
    #pragma GCC unroll 8
    for (int c = 0; c < 8; ++c) {
        r[c] = _mm512_maskz_shuffle_f32x4(all, t[c], t[8 + c], 0x88);
        r[8 + c] = _mm512_maskz_shuffle_f32x4(all, t[c], t[8 + c], 0xdd);
    }
    #pragma GCC unroll 16
    for (int i = 0; i < 16; ++i) _mm512_storeu_ps(dst + size_t(i) * ldd, r[i]);
}
#endif

}  // namespace

void transpose_weights(const float* W, int out, int in, float* Wt, int ldw) {
    int j0 = 0;
#ifdef PACKED_LINEAR_AVX512
    if (cpu_has_avx512()) {
        // whole 16 x 16 blocks in registers, the last inputs of each block of 16 rows by loops
        const int whole = in / 16 * 16;
        for (; j0 + 16 <= out; j0 += 16) {
            for (int p0 = 0; p0 < whole; p0 += 16)
                transpose16(W + size_t(j0) * in + p0, in, Wt + size_t(p0) * ldw + j0, ldw);
            transpose_scalar(W + size_t(j0) * in + whole, in, 16, in - whole, Wt + size_t(whole) * ldw + j0, ldw);
        }
    }
#endif
    transpose_scalar(W + size_t(j0) * in, in, out - j0, in, Wt + j0, ldw);
}

void packed_linear_forward(const float* x, const float* Wt, int ldw, const float* b, int B, int in,
                           int out, float* y) {
    if (B <= 0) return;
#ifdef PACKED_LINEAR_AVX512
    if (B == 1 && in <= kOneBlockMaxIn && gemm_row_is_avx512(in, out)) {
        gemv_avx512(x, Wt, ldw, b, in, out, y);
        return;
    }
#endif
    // every row starts as the bias, then x W^T is added (linear_forward's order)
    for (int r = 0; r < B; ++r) std::memcpy(y + size_t(r) * out, b, size_t(out) * sizeof(float));
    gemm_nn(B, out, in, x, in, Wt, ldw, y, out, true);
}
