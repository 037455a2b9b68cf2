// Internal to the kernel files core/gemm_{avx512,avx2,portable}.cpp: the blocked GEMM driver,
// a template over one micro-kernel family. Each kernel file includes it once, so the driver is
// compiled for that file's instruction set. Everything here has internal linkage (anonymous
// namespace): no inline function compiled for one instruction set can leak into another file.
//
// Loop structure (BLIS-like, sized for the 1..15360 x 300 x 300 products of the networks):
//   tiles = (NR-column panel of C) x (chunk of rows); tiles are independent and each is computed
//   by one thread, k in blocks of equal size (at most kKcMax, from k alone). A is read in place,
//   by rows (nn, nt) or by columns (tn); B is read in place when its rows are contiguous (nn, tn),
//   else (nt) each column panel is packed by transposition into (k x NR), just before its tiles
//   when serial, all panels up front when threaded. A one-column product (n = 1) instead runs
//   Kernel::gemv on groups of rows, serially.
// Determinism: every element of C is the sum over p in increasing order, one multiply-add per
// term from zero inside each k block, the blocks added to C in order. No path (row count, column
// count, A layout, packed or not, thread count) changes that, so a row of C has the same bits
// whatever else is computed with it.
// Kernel contract:
//   Kernel::run<ALayout>(mr, nr, kc, a, lda, b, b_rs, c, ldc, accumulate, ep) computes
//     C (mr x nr) [+]= A (mr x kc) B (kc x nr) with mr <= Kernel::MR, nr <= Kernel::NR, where
//     A(r, p) = a[r * lda + p] (ALayout::rows) or a[p * lda + r] (ALayout::columns) and
//     B(p, j) = b[p * b_rs + j]; rows of A past mr and columns of B past nr are not read. Each
//     element must be computed the same way for every mr, nr and layout (from zero, one
//     multiply-add per p in increasing order, then added to C when accumulating), then, when ep
//     is not null, finished by it in registers (TileEpilogue) before it is stored.
//   Kernel::pack_b(b, ldb, k, nr, dst) writes dst (k x NR), dst[p * NR + j] = b[j * ldb + p] for
//     j < nr: the transpose of nr rows of a row-major matrix (columns past nr are unspecified).
//   Kernel::gemv<ALayout>(mr, kc, a, lda, b, b_rs, c, ldc, accumulate) is the one-column case
//     (n = 1, B(p, 0) = b[p * b_rs]) for mr <= Kernel::MV rows, vectorised over the rows, each
//     element computed as run computes it.
// Epilogue (GemmArgs::epilogue): the kernel finishes each element before storing it: the bias
// is added to the first k block's sum (stored, not accumulated), the ReLU, gate or scale applied to the
// last block's, so every element gets bias + block 1 + block 2 ... as when C is preset to the
// bias, then the elementwise function, as a separate pass would.
#pragma once
#include <cstddef>

#include "core/float_env.h"
#include "core/gemm_internal.h"

namespace {

// what one kernel call does to its tile before storing it, each pointer offset to the tile
struct TileEpilogue {
    const float* row_bias;   // (mr) out = row_bias[r] + out, or null
    const float* col_bias;   // (nr) out = col_bias[j] + out, or null
    bool relu;               // out = out > 0 ? out : 0
    const float* gate;       // (mr x ld_gate) out = gate(r, j) > 0 ? out : 0, or null
    int ld_gate;
    const float* scale;      // (mr x ld_scale) out = out * scale(r, j), or null
    int ld_scale;
};

constexpr int kKcMax = kGemmKBlockMax;   // a (kc x 32) float panel of B stays in a 48 KiB L1

enum class ALayout { rows, columns };

// the layout of one product's tiles
struct TileGrid {
    int n_panels, row_chunks, panels_per_chunk, kc_step;
};

// the epilogue of the kernel call on C rows [i0, ...) x columns [j0, ...) for one k block: the
// bias after the first block, the ReLU, gate or scale after the last; false when there is nothing
// to do
bool tile_epilogue(const GemmArgs& g, int i0, int j0, bool first, bool last, TileEpilogue* out) {
    if (!g.epilogue) return false;
    const GemmEpilogue& e = *g.epilogue;
    out->row_bias = first && e.row_bias ? e.row_bias + i0 : nullptr;
    out->col_bias = first && e.col_bias ? e.col_bias + j0 : nullptr;
    out->relu = last && e.relu;
    out->gate = last && e.gate ? e.gate + size_t(i0) * e.ld_gate + j0 : nullptr;
    out->ld_gate = e.ld_gate;
    out->scale = last && e.scale ? e.scale + size_t(i0) * e.ld_scale + j0 : nullptr;
    out->ld_scale = e.ld_scale;
    return out->row_bias || out->col_bias || out->relu || out->gate || out->scale;
}

// the epilogue on C rows [i0, i0 + mr) x columns [j0, j0 + nr) as stored (plain loops, for the
// one-column and empty products)
void finish_stored(const GemmArgs& g, int i0, int mr, int j0, int nr, bool first, bool last) {
    TileEpilogue ep;
    if (!tile_epilogue(g, i0, j0, first, last, &ep)) return;
    for (int r = 0; r < mr; ++r) {
        float* c = g.c + size_t(i0 + r) * g.ldc + j0;
        for (int j = 0; j < nr; ++j) {
            float v = c[j];
            if (ep.row_bias) v = ep.row_bias[r] + v;
            if (ep.col_bias) v = ep.col_bias[j] + v;
            if (ep.relu) v = v > 0.0f ? v : 0.0f;
            if (ep.gate) v = ep.gate[size_t(r) * ep.ld_gate + j] > 0.0f ? v : 0.0f;
            if (ep.scale) v = v * ep.scale[size_t(r) * ep.ld_scale + j];
            c[j] = v;
        }
    }
}

// an empty product (m, n or k <= 0) done: C zeroed unless accumulating, then the epilogue (k = 0);
// false when there is a product to compute
bool finish_empty(const GemmArgs& g) {
    if (g.m <= 0 || g.n <= 0) return true;
    if (g.k > 0) return false;
    if (!g.accumulate)
        for (int i = 0; i < g.m; ++i)
            for (int j = 0; j < g.n; ++j) g.c[size_t(i) * g.ldc + j] = 0.0f;
    finish_stored(g, 0, g.m, 0, g.n, true, true);
    return true;
}

// C tile (rows of one chunk x NR columns of one panel); b (k x nr) is the panel's B, row stride b_rs
template <class Kernel, ALayout L>
void compute_tile(const GemmArgs& g, const TileGrid& t, int tile, const float* b, int b_rs) {
    constexpr int MR = Kernel::MR, NR = Kernel::NR;
    const int panel = tile / t.row_chunks;
    const int chunk = tile % t.row_chunks;
    const int j0 = panel * NR;
    const int nr = g.n - j0 < NR ? g.n - j0 : NR;
    const int i_begin = chunk * t.panels_per_chunk * MR;
    const int i_end = i_begin + t.panels_per_chunk * MR < g.m ? i_begin + t.panels_per_chunk * MR : g.m;
    const int lda = L == ALayout::rows ? g.a_rs : g.a_cs;
    for (int p0 = 0; p0 < g.k; p0 += t.kc_step) {
        const int kc = g.k - p0 < t.kc_step ? g.k - p0 : t.kc_step;
        const bool acc = g.accumulate || p0 > 0;
        for (int i0 = i_begin; i0 < i_end; i0 += MR) {
            const int mr = i_end - i0 < MR ? i_end - i0 : MR;
            const float* a = g.a + size_t(i0) * g.a_rs + size_t(p0) * g.a_cs;
            TileEpilogue ep;
            const bool finish = tile_epilogue(g, i0, j0, p0 == 0, p0 + kc == g.k, &ep);
            Kernel::template run<L>(mr, nr, kc, a, lda, b + size_t(p0) * b_rs, b_rs,
                                    g.c + size_t(i0) * g.ldc + j0, g.ldc, acc, finish ? &ep : nullptr);
        }
    }
}

// C (m x 1): the rows in groups of Kernel::MV, each k block by Kernel::gemv (serial: a
// one-column product is too small to split)
template <class Kernel, ALayout L>
void run_column(const GemmArgs& g, int kc_step) {
    const int lda = L == ALayout::rows ? g.a_rs : g.a_cs;
    for (int p0 = 0; p0 < g.k; p0 += kc_step) {
        const int kc = g.k - p0 < kc_step ? g.k - p0 : kc_step;
        const bool acc = g.accumulate || p0 > 0;
        for (int i0 = 0; i0 < g.m; i0 += Kernel::MV) {
            const int mr = g.m - i0 < Kernel::MV ? g.m - i0 : Kernel::MV;
            const float* a = g.a + size_t(i0) * g.a_rs + size_t(p0) * g.a_cs;
            Kernel::template gemv<L>(mr, kc, a, lda, g.b + size_t(p0) * g.b_rs, g.b_rs,
                                     g.c + size_t(i0) * g.ldc, g.ldc, acc);
            finish_stored(g, i0, mr, 0, 1, p0 == 0, p0 + kc == g.k);
        }
    }
}

// pack B's column panel into dst (k x NR)
template <class Kernel>
void pack_panel(const GemmArgs& g, int panel, float* dst) {
    constexpr int NR = Kernel::NR;
    const int j0 = panel * NR;
    const int nr = g.n - j0 < NR ? g.n - j0 : NR;
    Kernel::pack_b(g.b + size_t(j0) * g.b_cs, g.b_cs, g.k, nr, dst);
}

template <class Kernel, ALayout L>
void run_tiles(const GemmArgs& g, const TileGrid& t) {
    constexpr int NR = Kernel::NR;
    const bool packed = g.b_cs != 1;
    const int tiles = t.n_panels * t.row_chunks;
    if (g.threads <= 1) {
        // serial: each packed panel is used right after packing, while it is in L1
        for (int tile = 0; tile < tiles; ++tile) {
            const int panel = tile / t.row_chunks;
            if (!packed) {
                compute_tile<Kernel, L>(g, t, tile, g.b + size_t(panel) * NR, g.b_rs);
                continue;
            }
            if (tile % t.row_chunks == 0) pack_panel<Kernel>(g, panel, g.b_pack);
            compute_tile<Kernel, L>(g, t, tile, g.b_pack, NR);
        }
        return;
    }
    // workers take the caller's floating-point mode (flush-to-zero), so every tile is computed
    // the same way whichever thread runs it
    const FloatEnv env = float_env_get();
#pragma omp parallel num_threads(g.threads)
    {
        float_env_set(env);
        if (packed) {
#pragma omp for schedule(static)
            for (int panel = 0; panel < t.n_panels; ++panel)
                pack_panel<Kernel>(g, panel, g.b_pack + size_t(panel) * size_t(g.k) * NR);
        }
#pragma omp for schedule(static)
        for (int tile = 0; tile < tiles; ++tile) {
            const int panel = tile / t.row_chunks;
            if (packed)
                compute_tile<Kernel, L>(g, t, tile, g.b_pack + size_t(panel) * size_t(g.k) * NR, NR);
            else
                compute_tile<Kernel, L>(g, t, tile, g.b + size_t(panel) * NR, g.b_rs);
        }
    }
}

template <class Kernel>
void gemm_blocked(const GemmArgs& g) {
    constexpr int MR = Kernel::MR, NR = Kernel::NR;
    if (finish_empty(g)) return;
    TileGrid t;
    t.n_panels = (g.n + NR - 1) / NR;
    const int m_panels = (g.m + MR - 1) / MR;
    // split rows too when there are too few column panels to keep every thread busy
    t.row_chunks = 1;
    if (g.threads > 1 && t.n_panels < 2 * g.threads) {
        t.row_chunks = (2 * g.threads + t.n_panels - 1) / t.n_panels;
        const int max_chunks = (m_panels + 3) / 4;   // at least 4 row panels per chunk
        if (t.row_chunks > max_chunks) t.row_chunks = max_chunks > 0 ? max_chunks : 1;
    }
    t.panels_per_chunk = (m_panels + t.row_chunks - 1) / t.row_chunks;
    // k blocks of equal size, each at most kKcMax
    const int k_blocks = (g.k + kKcMax - 1) / kKcMax;
    t.kc_step = (g.k + k_blocks - 1) / k_blocks;
    if (g.n == 1) {
        if (g.a_cs == 1) run_column<Kernel, ALayout::rows>(g, t.kc_step);
        else run_column<Kernel, ALayout::columns>(g, t.kc_step);
        return;
    }
    if (g.a_cs == 1) run_tiles<Kernel, ALayout::rows>(g, t);
    else run_tiles<Kernel, ALayout::columns>(g, t);
}

}  // namespace
