// Internal to the kernel files core/gemm_{avx512,avx2,portable}.cpp: the blocked GEMM driver,
// a template over one micro-kernel family. Each kernel file includes it once, so the driver is
// compiled for that file's instruction set. Everything here has internal linkage (anonymous
// namespace): no inline function compiled for one instruction set can leak into another file.
//
// Loop structure (BLIS-like, sized for the 128..1280 x 300 x 300 products of the networks):
//   tiles = (NR-column panel of C) x (chunk of rows); tiles are independent and each is computed
//   by one thread, k in blocks of at most kKcMax, so the result does not depend on thread count.
//   A is packed once into (k x MR) panels (rows past m zero), so the kernel broadcasts from one
//   moving pointer; B is read in place when its rows are contiguous (nn, tn), else packed once
//   into (k x NR) panels (nt).
// Kernel contract: Kernel::run(mr, nr, kc, a, b, b_rs, c, ldc, accumulate) computes
//   C (mr x nr) [+]= A (mr x kc) B (kc x nr) with mr <= Kernel::MR, nr <= Kernel::NR, where A is
//   a packed panel (a[p * MR + r]) and B's rows are contiguous (b[p * b_rs + j]); columns past
//   nr of B may not be read.
#pragma once
#include <cstddef>

#include "core/gemm_internal.h"

namespace {

constexpr int kKcMax = 320;   // a (kc x 32) float panel of B stays in a 48 KiB L1

template <class Kernel>
void pack_a_panels(const GemmArgs& g, int panel_begin, int panel_end) {
    // a_pack[panel][p][r] = A(panel * MR + r, p), zero past m
    constexpr int MR = Kernel::MR;
    for (int panel = panel_begin; panel < panel_end; ++panel) {
        float* dst = g.a_pack + size_t(panel) * size_t(g.k) * MR;
        const int i0 = panel * MR;
        const int mr = g.m - i0 < MR ? g.m - i0 : MR;
        for (int p = 0; p < g.k; ++p) {
            const float* src = g.a + size_t(i0) * g.a_rs + size_t(p) * g.a_cs;
            for (int r = 0; r < mr; ++r) dst[p * MR + r] = src[size_t(r) * g.a_rs];
            for (int r = mr; r < MR; ++r) dst[p * MR + r] = 0.0f;
        }
    }
}

template <class Kernel>
void pack_b_panels(const GemmArgs& g, int panel_begin, int panel_end) {
    // b_pack[panel][p][jj] = B(p, panel * NR + jj), zero past n
    constexpr int NR = Kernel::NR;
    for (int panel = panel_begin; panel < panel_end; ++panel) {
        float* dst = g.b_pack + size_t(panel) * size_t(g.k) * NR;
        const int j0 = panel * NR;
        const int nr = g.n - j0 < NR ? g.n - j0 : NR;
        for (int jj = 0; jj < nr; ++jj) {
            const float* src = g.b + size_t(j0 + jj) * g.b_cs;
            for (int p = 0; p < g.k; ++p) dst[p * NR + jj] = src[size_t(p) * g.b_rs];
        }
        for (int jj = nr; jj < NR; ++jj)
            for (int p = 0; p < g.k; ++p) dst[p * NR + jj] = 0.0f;
    }
}

// the layout of one product's tiles
struct TileGrid {
    int n_panels, row_chunks, panels_per_chunk, kc_step;
    bool packed;
};

template <class Kernel>
void compute_tile(const GemmArgs& g, const TileGrid& t, int tile) {
    constexpr int MR = Kernel::MR, NR = Kernel::NR;
    const int panel = tile / t.row_chunks;
    const int chunk = tile % t.row_chunks;
    const int j0 = panel * NR;
    const int nr = g.n - j0 < NR ? g.n - j0 : NR;
    const int i_begin = chunk * t.panels_per_chunk * MR;
    const int i_end = i_begin + t.panels_per_chunk * MR < g.m ? i_begin + t.panels_per_chunk * MR : g.m;
    for (int p0 = 0; p0 < g.k; p0 += t.kc_step) {
        const int kc = g.k - p0 < t.kc_step ? g.k - p0 : t.kc_step;
        const bool acc = g.accumulate || p0 > 0;
        const float* b = t.packed ? g.b_pack + size_t(panel) * size_t(g.k) * NR + size_t(p0) * NR
                                  : g.b + size_t(p0) * g.b_rs + j0;
        const int b_rs = t.packed ? NR : g.b_rs;
        for (int i0 = i_begin; i0 < i_end; i0 += MR) {
            const int mr = i_end - i0 < MR ? i_end - i0 : MR;
            const float* a = g.a_pack + size_t(i0) * size_t(g.k) + size_t(p0) * MR;
            Kernel::run(mr, nr, kc, a, b, b_rs, g.c + size_t(i0) * g.ldc + j0, g.ldc, acc);
        }
    }
}

template <class Kernel>
void gemm_blocked(const GemmArgs& g) {
    constexpr int MR = Kernel::MR, NR = Kernel::NR;
    if (g.m <= 0 || g.n <= 0) return;
    if (g.k <= 0) {
        if (!g.accumulate)
            for (int i = 0; i < g.m; ++i)
                for (int j = 0; j < g.n; ++j) g.c[size_t(i) * g.ldc + j] = 0.0f;
        return;
    }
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
    t.packed = g.b_cs != 1;
    // k blocks of equal size, each at most kKcMax
    const int k_blocks = (g.k + kKcMax - 1) / kKcMax;
    t.kc_step = (g.k + k_blocks - 1) / k_blocks;
    const int tiles = t.n_panels * t.row_chunks;

    if (g.threads <= 1) {
        pack_a_panels<Kernel>(g, 0, m_panels);
        if (t.packed) pack_b_panels<Kernel>(g, 0, t.n_panels);
        for (int tile = 0; tile < tiles; ++tile) compute_tile<Kernel>(g, t, tile);
        return;
    }
#pragma omp parallel num_threads(g.threads)
    {
#pragma omp for schedule(static) nowait
        for (int panel = 0; panel < m_panels; ++panel) pack_a_panels<Kernel>(g, panel, panel + 1);
        if (t.packed) {
#pragma omp for schedule(static) nowait
            for (int panel = 0; panel < t.n_panels; ++panel) pack_b_panels<Kernel>(g, panel, panel + 1);
        }
#pragma omp barrier
#pragma omp for schedule(static)
        for (int tile = 0; tile < tiles; ++tile) compute_tile<Kernel>(g, t, tile);
    }
}

}  // namespace
