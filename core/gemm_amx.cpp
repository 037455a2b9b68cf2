// AMX kernel family "amx_bf16x3": every float operand is split into two bfloat16 numbers,
// hi = x rounded to 8 significant bits (to nearest even) and lo = x - hi rounded the same way,
// and each product is summed from three tile products, hi hi + hi lo + lo hi, in float
// accumulator tiles. About 16 bits of each operand take part: a term a b can lose up to
// 3 * 2^-16 of |a b| (the dropped lo lo and the two roundings), against float32's 2^-24, so an
// element is within about (3 * 2^-16 + k 2^-24) sum |a b| of the exact sum. Measured on uniform
// operands at k = 300: 1.3e-6 of sum |a b| at worst, 2.9e-7 rms (float32: 2.5e-7, 2.4e-8).
// Subnormal operands count as zero (the conversion instruction flushes them); infinite
// operands and |x| > 3.39e38 give NaN (x - hi is not finite); NaN passes through. Opt-in (it
// is never chosen by default): gemm_force_kernel("amx_bf16x3").
//
// One product, on each thread: a range of C's 32-column (or 32-row) blocks. The thread splits
// its rows of A into (mp x kp) hi and lo rows and its columns of B into (kp / 2 x np) pairs of
// rows interleaved as the tile unit reads them (VNNI: element (p, j) at [p / 2][j][p % 2]),
// with m, n and k rounded up to 32, the padding zero. C is computed in 32 x 32 blocks (2 x 2
// float tiles), each summing over all of k in steps of 32; a block's tiles go to a small buffer,
// and after the next block's products the accumulate and the epilogue are applied from it as
// the other families apply them (C + sum, then bias, ReLU, gate or scale). Every element is
// computed the same way whatever m, n, the layouts and the thread count: a block of C computed
// alone has the same bits as inside the whole product, and nn, nt and tn of the same operands
// agree bit for bit. (core/gemm.cpp sends this kernel only products of at least 64 x 64 x 24;
// smaller ones run the AVX-512 family.)
#if defined(__x86_64__) && defined(__linux__)
#pragma GCC target("avx512f,avx512vl,avx512dq,avx512bw,avx512bf16,fma,avx2,avx,bmi2,amx-tile,amx-bf16")
#include <immintrin.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cstdint>
#include <vector>

#include "core/float_env.h"
#include "core/gemm_avx512_parts.h"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace {

constexpr int kBlock = 32;   // rows and columns of C per block: 2 x 2 tiles of 16 x 16
constexpr int kStep = 32;    // k per tile product (16 pairs of bf16)

// (the all-lanes masked forms of the extraction, widening and shift below, as the plain ones
// trip gcc's uninitialised-value warning)
constexpr __mmask16 kAll = 0xFFFF;

// the floats of 16 bf16
inline __m512 widen(__m256i bf16) {
    return _mm512_castsi512_ps(_mm512_maskz_slli_epi32(kAll, _mm512_maskz_cvtepu16_epi32(kAll, bf16), 16));
}

// 32 bf16: x0 rounded (to nearest even) in lanes 0-15, x1 in 16-31; and those as floats
inline __m512i round_bf16(__m512 x0, __m512 x1, __m512* h0, __m512* h1) {
    const __m512i both = __m512i(_mm512_cvtne2ps_pbh(x1, x0));
    *h0 = widen(_mm512_maskz_extracti64x4_epi64(__mmask8(0xF), both, 0));
    *h1 = widen(_mm512_maskz_extracti64x4_epi64(__mmask8(0xF), both, 1));
    return both;
}

// hi and lo of 32 consecutive floats x0 (the first 16) and x1, as 32 bf16 each in that order
inline void split32(__m512 x0, __m512 x1, __m512i* hi, __m512i* lo) {
    __m512 h0, h1;
    *hi = round_bf16(x0, x1, &h0, &h1);
    *lo = __m512i(_mm512_cvtne2ps_pbh(_mm512_sub_ps(x1, h1), _mm512_sub_ps(x0, h0)));
}

// hi and lo of row p (x0) and row p + 1 (x1) of B, interleaved as the tile unit reads pairs:
// 16-bit lane 2 j holds [p][j], lane 2 j + 1 holds [p + 1][j]
inline void split_pair(__m512 x0, __m512 x1, __m512i* hi, __m512i* lo) {
    const __m512i order = _mm512_set_epi16(31, 15, 30, 14, 29, 13, 28, 12, 27, 11, 26, 10, 25, 9, 24, 8,
                                           23, 7, 22, 6, 21, 5, 20, 4, 19, 3, 18, 2, 17, 1, 16, 0);
    __m512 h0, h1;
    *hi = _mm512_permutexvar_epi16(order, round_bf16(x0, x1, &h0, &h1));
    *lo = _mm512_permutexvar_epi16(order, __m512i(_mm512_cvtne2ps_pbh(_mm512_sub_ps(x1, h1), _mm512_sub_ps(x0, h0))));
}

// the split operands of C's rows [i0, i0 + m) x columns [j0, j0 + n), one part of a product;
// mp, np: m and n rounded up to 32; each array starts on a cache line
struct SplitOperands {
    int i0, m, mp;
    int j0, n, np;
    int kp;           // k rounded up to 32
    uint16_t* a_hi;   // (mp x kp) rows i0 .. of A
    uint16_t* a_lo;
    uint16_t* b_hi;   // (kp / 2 x np x 2) columns j0 .. of B
    uint16_t* b_lo;
};

// r[v] = lanes of x[(row0 + v) * stride + col0 ...] for v < count, zero for the others (the
// address of a row past the count is never formed)
void load16(const float* x, int row0, int stride, int col0, int count, __mmask16 lanes, __m512 r[16]) {
    for (int v = 0; v < 16; ++v)
        r[v] = v < count ? _mm512_maskz_loadu_ps(lanes, x + size_t(row0 + v) * stride + col0) : _mm512_setzero_ps();
}

// r[v] = X(r0 + v, c0 .. c0 + 15) of the (rows x cols) matrix X, element (i, j) at
// x[i * rs + j * cs] with rs or cs = 1; zero past X's edges
void load_rows16(const float* x, int rs, int cs, int rows, int cols, int r0, int c0, __m512 r[16]) {
    if (cs == 1) {
        load16(x, r0, rs, c0, rows - r0, first_lanes(cols - c0), r);
    } else {
        load16(x, c0, cs, r0, cols - c0, first_lanes(rows - r0), r);
        transpose16(r);
    }
}

// A's hi and lo for the part's rows
void split_a(const GemmArgs& g, const SplitOperands& s) {
    for (int r0 = 0; r0 < s.mp; r0 += 16)
        for (int p0 = 0; p0 < s.kp; p0 += 32) {
            __m512 first[16], second[16];   // rows r0 .. r0 + 15 at p0 .. p0 + 15, p0 + 16 ..
            load_rows16(g.a, g.a_rs, g.a_cs, g.m, g.k, s.i0 + r0, p0, first);
            load_rows16(g.a, g.a_rs, g.a_cs, g.m, g.k, s.i0 + r0, p0 + 16, second);
            for (int r = 0; r < 16; ++r) {
                __m512i hi, lo;
                split32(first[r], second[r], &hi, &lo);
                const size_t at = size_t(r0 + r) * s.kp + p0;
                _mm512_store_si512(reinterpret_cast<__m512i*>(s.a_hi + at), hi);
                _mm512_store_si512(reinterpret_cast<__m512i*>(s.a_lo + at), lo);
            }
        }
}

// B's interleaved hi and lo for the part's columns
void split_b(const GemmArgs& g, const SplitOperands& s) {
    for (int c0 = 0; c0 < s.np; c0 += 16) {
        const int j0 = s.j0 + c0;
        for (int p0 = 0; p0 < s.kp; p0 += 16) {
            __m512 r[16];   // r[q] = B(p0 + q, j0 .. j0 + 15)
            load_rows16(g.b, g.b_rs, g.b_cs, g.k, g.n, p0, j0, r);
            for (int q = 0; q < 16; q += 2) {
                __m512i hi, lo;
                split_pair(r[q], r[q + 1], &hi, &lo);
                const size_t at = (size_t(p0 + q) / 2 * s.np + c0) * 2;
                _mm512_store_si512(reinterpret_cast<__m512i*>(s.b_hi + at), hi);
                _mm512_store_si512(reinterpret_cast<__m512i*>(s.b_lo + at), lo);
            }
        }
    }
}

struct alignas(64) TileConfig {
    uint8_t palette, start_row, reserved[14];
    uint16_t bytes_per_row[16];
    uint8_t rows[16];
};

// tiles 0-3: the block's float sums (16 x 16 each); 4, 5: two row tiles of A (16 x 32 bf16);
// 6, 7: two column tiles of B (16 pairs x 16 columns)
void configure_tiles() {
    TileConfig config{};
    config.palette = 1;
    for (int t = 0; t < 8; ++t) config.rows[t] = 16, config.bytes_per_row[t] = 64;
    _tile_loadconfig(&config);
}

// sums[t] (16 x 16 each) = the float sums in tiles 0-3 (tile numbers must be literals)
void store_sums(float (*sums)[256]) {
    _tile_stored(0, sums[0], 64);
    _tile_stored(1, sums[1], 64);
    _tile_stored(2, sums[2], 64);
    _tile_stored(3, sums[3], 64);
}

// C tile (ti, tj) from its sums (16 x 16): C + sum when accumulating, then the epilogue
void finish_tile(const GemmArgs& g, const float* sum, int ti, int tj) {
    TileEpilogue ep;
    const bool finishing = tile_epilogue(g, ti, tj, true, true, &ep);
    const __mmask16 mask = first_lanes(g.n - tj);
    for (int r = 0; r < 16 && ti + r < g.m; ++r) {
        float* c = g.c + size_t(ti + r) * g.ldc + tj;
        __m512 out = _mm512_load_ps(sum + 16 * r);
        if (g.accumulate) out = _mm512_add_ps(_mm512_maskz_loadu_ps(mask, c), out);
        if (finishing) out = finish(ep, r, 0, mask, out);
        _mm512_mask_storeu_ps(c, mask, out);
    }
}

// the part's 32 x 32 block of C at rows r0, columns c0 (of the part) from its four tiles' sums
void finish_block(const GemmArgs& g, const SplitOperands& s, int r0, int c0, float (*sums)[256]) {
    const int i0 = s.i0 + r0, j0 = s.j0 + c0;
    const bool lower = r0 + 16 < s.m, right = c0 + 16 < s.n;
    if (r0 < s.m && c0 < s.n) finish_tile(g, sums[0], i0, j0);
    if (r0 < s.m && right) finish_tile(g, sums[1], i0, j0 + 16);
    if (lower && c0 < s.n) finish_tile(g, sums[2], i0 + 16, j0);
    if (lower && right) finish_tile(g, sums[3], i0 + 16, j0 + 16);
}

// tiles 4, 5 = rows 0-15 and 16-31 of a block's split A at a (row stride kp bf16), one k step
inline void load_a_tiles(const uint16_t* a, int kp) {
    _tile_loadd(4, a, kp * 2);
    _tile_loadd(5, a + 16 * kp, kp * 2);
}

// tiles 6, 7 = columns 0-15 and 16-31 of a block's split B at b (row stride in bytes), one k step
inline void load_b_tiles(const uint16_t* b, int stride) {
    _tile_loadd(6, b, stride);
    _tile_loadd(7, b + 32, stride);
}

// the block's sums (tiles 0-3) += the 2 x 2 products of tiles 4, 5 and 6, 7
inline void block_products() {
    _tile_dpbf16ps(0, 4, 6);
    _tile_dpbf16ps(1, 4, 7);
    _tile_dpbf16ps(2, 5, 6);
    _tile_dpbf16ps(3, 5, 7);
}

// the part's 32 x 32 blocks of C, column block major (the B columns of a block stay in L1 while
// the row blocks pass). A block's sums are stored to a buffer and finished after the next
// block's tile products, when the stores have long completed: reading them back at once stalls.
void compute_blocks(const GemmArgs& g, const SplitOperands& s) {
    configure_tiles();
    const int row_blocks = s.mp / kBlock, blocks = row_blocks * (s.np / kBlock);
    const int b_stride = s.np * 4;   // bytes between B tile rows
    alignas(64) float sums[4][256];   // the previous block's sums
    for (int block = 0; block < blocks; ++block) {
        const int r0 = block % row_blocks * kBlock, c0 = block / row_blocks * kBlock;
        _tile_zero(0);
        _tile_zero(1);
        _tile_zero(2);
        _tile_zero(3);
        const uint16_t* a_hi = s.a_hi + size_t(r0) * s.kp;
        const uint16_t* a_lo = s.a_lo + size_t(r0) * s.kp;
        for (int p0 = 0; p0 < s.kp; p0 += kStep) {
            const size_t b_at = (size_t(p0) / 2 * s.np + c0) * 2;
            load_a_tiles(a_hi + p0, s.kp);
            load_b_tiles(s.b_hi + b_at, b_stride);
            block_products();   // hi hi
            load_b_tiles(s.b_lo + b_at, b_stride);
            block_products();   // hi lo
            load_a_tiles(a_lo + p0, s.kp);
            load_b_tiles(s.b_hi + b_at, b_stride);
            block_products();   // lo hi
        }
        if (block > 0) {
            const int prev = block - 1;
            finish_block(g, s, prev % row_blocks * kBlock, prev / row_blocks * kBlock, sums);
        }
        store_sums(sums);
    }
    const int last = blocks - 1;
    finish_block(g, s, last % row_blocks * kBlock, last / row_blocks * kBlock, sums);
    _tile_release();
}

// a cache-line aligned array of count uint16 in v, grown as needed
uint16_t* aligned_bf16(std::vector<uint16_t>* v, size_t count) {
    constexpr size_t slack = 64 / sizeof(uint16_t);
    if (v->size() < count + slack) v->resize(count + slack);
    const uintptr_t at = reinterpret_cast<uintptr_t>(v->data());
    return v->data() + (((at + 63) & ~uintptr_t(63)) - at) / sizeof(uint16_t);
}

// part `part` of `parts` of the product, on the calling thread: a range of C's 32-column
// blocks (when B is the larger operand) or of its 32-row blocks, with all of the other side.
// Each part splits the operands it reads into this thread's own buffers, so the parts share
// nothing and need no barrier; the smaller operand is split by every part.
void run_part(const GemmArgs& g, int part, int parts) {
    SplitOperands s;
    s.i0 = 0, s.m = g.m, s.j0 = 0, s.n = g.n;
    const int row_blocks = (g.m + kBlock - 1) / kBlock, col_blocks = (g.n + kBlock - 1) / kBlock;
    const bool by_columns = col_blocks >= row_blocks;
    const int split = by_columns ? col_blocks : row_blocks;
    const int begin = split * part / parts * kBlock, end = split * (part + 1) / parts * kBlock;
    int& start = by_columns ? s.j0 : s.i0;
    int& count = by_columns ? s.n : s.m;
    start = begin;
    count = (end < count ? end : count) - begin;
    if (count <= 0) return;
    s.mp = (s.m + kBlock - 1) / kBlock * kBlock;
    s.np = (s.n + kBlock - 1) / kBlock * kBlock;
    s.kp = (g.k + kStep - 1) / kStep * kStep;
    // grown to the largest part this thread has split, then reused
    thread_local std::vector<uint16_t> a_hi, a_lo, b_hi, b_lo;
    s.a_hi = aligned_bf16(&a_hi, size_t(s.mp) * s.kp);
    s.a_lo = aligned_bf16(&a_lo, size_t(s.mp) * s.kp);
    s.b_hi = aligned_bf16(&b_hi, size_t(s.kp) * s.np);
    s.b_lo = aligned_bf16(&b_lo, size_t(s.kp) * s.np);
    split_a(g, s);
    split_b(g, s);
    compute_blocks(g, s);
}

}  // namespace

bool gemm_amx_permitted() {
    // ARCH_REQ_XCOMP_PERM for XFEATURE_XTILEDATA: Linux hands out the tile state on request
    static const bool permitted = __builtin_cpu_supports("amx-tile") &&
                                  __builtin_cpu_supports("amx-bf16") &&
                                  __builtin_cpu_supports("avx512bf16") &&
                                  syscall(SYS_arch_prctl, 0x1023, 18) == 0;
    return permitted;
}

void gemm_amx_bf16x3(const GemmArgs& g) {
    if (finish_empty(g)) return;
    if (g.threads <= 1) {
        run_part(g, 0, 1);
        return;
    }
#ifdef _OPENMP
    // workers take the caller's floating-point mode, as in the other families
    const FloatEnv env = float_env_get();
#pragma omp parallel num_threads(g.threads)
    {
        float_env_set(env);
        run_part(g, omp_get_thread_num(), omp_get_num_threads());
    }
#endif
}

#endif
