// Cholesky factor, triangular solves and log-determinant in plain loops.
#include "core/chol.h"

#include <cmath>
#include <cstdio>

#include "core/vector_clones.h"

// hot kernels are compiled per x86-64 level (core/vector_clones.h); every multiply-add is an
// explicit std::fma, so all copies give the same bits

namespace {

// sum_k a[k] b[k] over n terms in a fixed order: 8 interleaved partial sums combined pairwise
INLINE_KERNEL double dot(const double* a, const double* b, int n) {
    double s[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    int k = 0;
    for (; k + 8 <= n; k += 8)
        for (int l = 0; l < 8; ++l) s[l] = std::fma(a[k + l], b[k + l], s[l]);
    for (int l = 0; k + l < n; ++l) s[l] = std::fma(a[k + l], b[k + l], s[l]);
    return ((s[0] + s[4]) + (s[1] + s[5])) + ((s[2] + s[6]) + (s[3] + s[7]));
}

// Forward substitution for R rows (i0 .. i0+R-1) and W columns of L X = scale B, the rows of X
// above i0 already solved: X[i][c] = (scale B[i][c] - sum_{k<i} L[i][k] X[k][c]) * (1 / L[i][i]),
// the terms removed one fma at a time in increasing k. B and X point at column c0 of row 0 and
// may be the same matrix (in place, scale 1).
template <int R, int W>
INLINE_KERNEL void forward_block(const double* L, int ldl, int i0, double scale,
                                      const double* B, int ldb, double* X, int ldx) {
    double acc[R][W];
    for (int r = 0; r < R; ++r)
        for (int c = 0; c < W; ++c) acc[r][c] = scale * B[(i0 + r) * ldb + c];
    // rows above the block
    for (int k = 0; k < i0; ++k) {
        const double* xk = X + k * ldx;
        for (int r = 0; r < R; ++r) {
            const double l = -L[(i0 + r) * ldl + k];
            for (int c = 0; c < W; ++c) acc[r][c] = std::fma(l, xk[c], acc[r][c]);
        }
    }
    // the triangle inside the block
    for (int r = 0; r < R; ++r) {
        const double* Lr = L + (i0 + r) * ldl;
        for (int k = 0; k < r; ++k) {
            const double l = -Lr[i0 + k];
            for (int c = 0; c < W; ++c) acc[r][c] = std::fma(l, acc[k][c], acc[r][c]);
        }
        const double inv = 1.0 / Lr[i0 + r];
        for (int c = 0; c < W; ++c) acc[r][c] *= inv;
    }
    for (int r = 0; r < R; ++r)
        for (int c = 0; c < W; ++c) X[(i0 + r) * ldx + c] = acc[r][c];
}

// all rows of L X = scale B for W columns
template <int W>
INLINE_KERNEL void forward_columns(const double* L, int n, int ldl, double scale,
                                        const double* B, int ldb, double* X, int ldx) {
    int i = 0;
    for (; i + 4 <= n; i += 4) forward_block<4, W>(L, ldl, i, scale, B, ldb, X, ldx);
    for (; i < n; ++i) forward_block<1, W>(L, ldl, i, scale, B, ldb, X, ldx);
}

// every column of L X = scale B: panels of 32 columns (the register block), then 8, then 1
INLINE_KERNEL void forward_all(const double* L, int n, int ldl, double scale,
                                    const double* B, int ldb, double* X, int m, int ldx) {
    int c = 0;
    for (; c + 32 <= m; c += 32) forward_columns<32>(L, n, ldl, scale, B + c, ldb, X + c, ldx);
    for (; c + 8 <= m; c += 8) forward_columns<8>(L, n, ldl, scale, B + c, ldb, X + c, ldx);
    for (; c < m; ++c) forward_columns<1>(L, n, ldl, scale, B + c, ldb, X + c, ldx);
}

// Back substitution for R rows (i1-R+1 .. i1) and W columns of L^T X = B, the rows below i1
// already solved: X[i][c] = (B[i][c] - sum_{k>i} L[k][i] X[k][c]) * (1 / L[i][i]), the sum taken
// in decreasing k.
template <int R, int W>
INLINE_KERNEL void backward_block(const double* L, int n, int ldl, int i1, double* B,
                                       int ldb) {
    const int i0 = i1 - R + 1;
    double acc[R][W];
    for (int r = 0; r < R; ++r)
        for (int c = 0; c < W; ++c) acc[r][c] = B[(i0 + r) * ldb + c];
    // rows below the block
    for (int k = n - 1; k > i1; --k) {
        const double* xk = B + k * ldb;
        const double* Lk = L + k * ldl;
        for (int r = 0; r < R; ++r) {
            const double l = -Lk[i0 + r];
            for (int c = 0; c < W; ++c) acc[r][c] = std::fma(l, xk[c], acc[r][c]);
        }
    }
    // the triangle inside the block, bottom row first
    for (int r = R - 1; r >= 0; --r) {
        for (int k = R - 1; k > r; --k) {
            const double l = -L[(i0 + k) * ldl + i0 + r];
            for (int c = 0; c < W; ++c) acc[r][c] = std::fma(l, acc[k][c], acc[r][c]);
        }
        const double inv = 1.0 / L[(i0 + r) * ldl + i0 + r];
        for (int c = 0; c < W; ++c) acc[r][c] *= inv;
    }
    for (int r = 0; r < R; ++r)
        for (int c = 0; c < W; ++c) B[(i0 + r) * ldb + c] = acc[r][c];
}

template <int W>
INLINE_KERNEL void backward_columns(const double* L, int n, int ldl, double* B, int ldb) {
    int i = n - 1;
    for (; i - 3 >= 0; i -= 4) backward_block<4, W>(L, n, ldl, i, B, ldb);
    for (; i >= 0; --i) backward_block<1, W>(L, n, ldl, i, B, ldb);
}

}  // namespace

VECTOR_CLONES
int chol_factor(double* A, int n, int lda, double* pivot) {
    // right-looking: once column j of L is final it is mirrored into row j of the strict upper
    // triangle, so removing its outer product from the trailing rows reads it contiguously
    for (int j = 0; j < n; ++j) {
        double* Aj = A + j * lda;
        const double d = Aj[j];
        if (!(d > 0.0)) {
            if (pivot) *pivot = d;
            return j;
        }
        const double ljj = std::sqrt(d);
        Aj[j] = ljj;
        const double inv = 1.0 / ljj;
        for (int i = j + 1; i < n; ++i) {
            A[i * lda + j] *= inv;
            Aj[i] = A[i * lda + j];
        }
        // A[i][k] -= L[i][j] L[k][j] for j < k <= i
        for (int i = j + 1; i < n; ++i) {
            double* Ai = A + i * lda;
            const double lij = -Ai[j];
            for (int k = j + 1; k <= i; ++k) Ai[k] = std::fma(lij, Aj[k], Ai[k]);
        }
    }
    return -1;
}

bool chol_factor_jitter(const double* A, int n, int lda, double* L, int ldl, double jitter_start,
                        double jitter_max, CholJitterInfo* info, std::string* error) {
    CholJitterInfo local;
    CholJitterInfo& out = info ? *info : local;
    out = CholJitterInfo();
    if (!(jitter_start > 0.0) || !(jitter_max >= jitter_start)) {
        if (error) {
            char buf[160];
            std::snprintf(buf, sizeof buf,
                          "cholesky: jitter range [%g, %g] is invalid (want 0 < start <= max)",
                          jitter_start, jitter_max);
            *error = buf;
        }
        return false;
    }
    // the tolerance lets a maximum written as start * 10^k be reached despite rounding
    for (double jitter = jitter_start; jitter <= jitter_max * (1.0 + 1e-9); jitter *= 10.0) {
        // copy the lower triangle and add the jitter to the diagonal
        for (int i = 0; i < n; ++i) {
            for (int j = 0; j <= i; ++j) L[i * ldl + j] = A[i * lda + j];
            L[i * ldl + i] += jitter;
        }
        out.jitter = jitter;
        out.attempts++;
        double pivot = 0.0;
        const int failed = chol_factor(L, n, ldl, &pivot);
        if (failed < 0) {
            out.failed_pivot = -1;
            out.pivot_value = 0.0;
            return true;
        }
        out.failed_pivot = failed;
        out.pivot_value = pivot;
    }
    if (error) {
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      "cholesky failed: pivot %d of %d is %.6g with jitter %.3g "
                      "(%d attempts from %.3g)",
                      out.failed_pivot, n, out.pivot_value, out.jitter, out.attempts, jitter_start);
        *error = buf;
    }
    return false;
}

VECTOR_CLONES
void tri_solve_l(const double* L, int n, int ldl, double* x) {
    for (int i = 0; i < n; ++i) {
        const double* Li = L + i * ldl;
        x[i] = (x[i] - dot(Li, x, i)) * (1.0 / Li[i]);
    }
}

VECTOR_CLONES
void tri_solve_lt(const double* L, int n, int ldl, double* x) {
    // column-oriented: once x[i] is final, remove its share from the rows above
    for (int i = n - 1; i >= 0; --i) {
        const double* Li = L + i * ldl;
        x[i] *= 1.0 / Li[i];
        const double xi = -x[i];
        for (int k = 0; k < i; ++k) x[k] = std::fma(Li[k], xi, x[k]);
    }
}

void chol_solve(const double* L, int n, int ldl, double* x) {
    tri_solve_l(L, n, ldl, x);
    tri_solve_lt(L, n, ldl, x);
}

VECTOR_CLONES
void tri_solve_l_mat(const double* L, int n, int ldl, double* B, int m, int ldb) {
    forward_all(L, n, ldl, 1.0, B, ldb, B, m, ldb);
}

VECTOR_CLONES
void tri_solve_l_mat_from(const double* L, int n, int ldl, double scale, const double* B,
                          int ldb, double* X, int m, int ldx) {
    forward_all(L, n, ldl, scale, B, ldb, X, m, ldx);
}

VECTOR_CLONES
void tri_solve_lt_mat(const double* L, int n, int ldl, double* B, int m, int ldb) {
    int c = 0;
    for (; c + 32 <= m; c += 32) backward_columns<32>(L, n, ldl, B + c, ldb);
    for (; c + 8 <= m; c += 8) backward_columns<8>(L, n, ldl, B + c, ldb);
    for (; c < m; ++c) backward_columns<1>(L, n, ldl, B + c, ldb);
}

double chol_logdet(const double* L, int n, int ldl) {
    double s = 0.0;
    for (int i = 0; i < n; ++i) s += std::log(L[i * ldl + i]);
    return 2.0 * s;
}
