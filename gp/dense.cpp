// Register-tiled double-precision products, compiled per x86-64 level.
#include "gp/dense.h"

#include <cmath>

#include "core/vector_clones.h"

namespace {

// 8 doubles as one value (gcc vector extension: one zmm, two ymm or four xmm registers); only
// lane-wise + and * are used on it, so each lane is an independent partial sum
typedef double Lanes8 __attribute__((vector_size(64)));

// (vectors are passed by pointer or reference: by value their ABI would differ per clone)

// acc[l] += a[l] * b[l] for each lane, one rounding per lane
INLINE_KERNEL void fma8(Lanes8* acc, const Lanes8& a, const Lanes8& b) {
    for (int l = 0; l < 8; ++l) (*acc)[l] = std::fma(a[l], b[l], (*acc)[l]);
}
INLINE_KERNEL void load8(Lanes8* v, const double* p) { __builtin_memcpy(v, p, sizeof *v); }

// ---- products summed along k one term at a time (nn, tn, upper)

// C (R x W) [+]= A (R x k) B (k x W), element (r, kk) of A at a[r * a_rs + kk * a_cs]; each
// element accumulates its terms one fma at a time in increasing kk. The columns are handled as
// W / 8 groups of 8 (W = 1 is a single column). The pragmas steer gcc: the row and group loops
// are unrolled, the 8 columns of a group are left to the loop vectoriser (one vector), so the
// accumulators stay in registers.
template <int R, int W>
INLINE_KERNEL void axpy_block(int k, const double* a, int a_rs, int a_cs, const double* b,
                                 int ldb, double* c, int ldc, bool accumulate) {
    constexpr int L = W < 8 ? W : 8, V = W / L;
    double acc[R][V][L];
    #pragma GCC unroll 4
    for (int r = 0; r < R; ++r)
        #pragma GCC unroll 4
        for (int v = 0; v < V; ++v)
            #pragma GCC unroll 1
            for (int l = 0; l < L; ++l) acc[r][v][l] = accumulate ? c[r * ldc + v * L + l] : 0.0;
    for (int kk = 0; kk < k; ++kk) {
        const double* bk = b + kk * ldb;
        #pragma GCC unroll 4
        for (int r = 0; r < R; ++r) {
            const double av = a[r * a_rs + kk * a_cs];
            #pragma GCC unroll 4
            for (int v = 0; v < V; ++v)
                #pragma GCC unroll 1
                for (int l = 0; l < L; ++l)
                    acc[r][v][l] = std::fma(av, bk[v * L + l], acc[r][v][l]);
        }
    }
    #pragma GCC unroll 4
    for (int r = 0; r < R; ++r)
        #pragma GCC unroll 4
        for (int v = 0; v < V; ++v)
            #pragma GCC unroll 1
            for (int l = 0; l < L; ++l) c[r * ldc + v * L + l] = acc[r][v][l];
}

// rows of B packed per panel: a contiguous copy avoids the cache-set conflicts of a B whose
// rows are far apart (e.g. 2048 doubles, a multiple of 4 KiB)
constexpr int kPackRows = 64;
constexpr int kPackMinLd = 512;

// which parts of a product the panels compute
enum class Part {
    full,
    b_upper,   // B (k x p) is zero below its diagonal: skip B's rows past the panel
    c_upper,   // only C's elements on or above its diagonal are wanted: skip rows past the panel
};

// the rows of one column panel of width W starting at column j. The panel's rows of B are
// packed kPackRows at a time; each pass continues the same fma chain from C, so the blocking
// does not change any bits.
template <int W>
INLINE_KERNEL void axpy_panel(int m, int k, int j, Part part, const double* a, int a_rs,
                                 int a_cs, const double* b, int ldb, double* c, int ldc,
                                 bool accumulate) {
    const int k_end = part == Part::b_upper && j + W < k ? j + W : k;
    const int m_end = part == Part::c_upper && j + W < m ? j + W : m;
    // pack when B's rows are far apart and more than one row block will read them
    const bool pack = m_end > 4 && ldb >= kPackMinLd;
    alignas(64) double panel[kPackRows * W];
    int k0 = 0;
    do {
        const int kc = k_end - k0 < kPackRows ? k_end - k0 : kPackRows;
        const double* bk = b + k0 * ldb + j;
        int ldp = ldb;
        if (pack) {
            for (int kk = 0; kk < kc; ++kk)
                for (int jj = 0; jj < W; ++jj) panel[kk * W + jj] = bk[kk * ldb + jj];
            bk = panel;
            ldp = W;
        }
        const bool add = accumulate || k0 > 0;
        const double* ak = a + k0 * a_cs;
        int i = 0;
        for (; i + 4 <= m_end; i += 4)
            axpy_block<4, W>(kc, ak + i * a_rs, a_rs, a_cs, bk, ldp, c + i * ldc + j, ldc, add);
        for (; i < m_end; ++i)
            axpy_block<1, W>(kc, ak + i * a_rs, a_rs, a_cs, bk, ldp, c + i * ldc + j, ldc, add);
        k0 += kc;
    } while (k0 < k_end);
}

// C (m x p) [+]= A (m x k) B (k x p) in column panels of 32, then 8, then 1 (a panel of B stays
// in cache while every row block passes over it)
INLINE_KERNEL void axpy_product(int m, int p, int k, Part part, const double* a, int a_rs,
                                   int a_cs, const double* b, int ldb, double* c, int ldc,
                                   bool accumulate) {
    int j = 0;
    for (; j + 32 <= p; j += 32)
        axpy_panel<32>(m, k, j, part, a, a_rs, a_cs, b, ldb, c, ldc, accumulate);
    for (; j + 8 <= p; j += 8)
        axpy_panel<8>(m, k, j, part, a, a_rs, a_cs, b, ldb, c, ldc, accumulate);
    for (; j < p; ++j) axpy_panel<1>(m, k, j, part, a, a_rs, a_cs, b, ldb, c, ldc, accumulate);
}

// ---- products of rows against rows (nt, dots)

// the fixed combination of 8 partial sums
INLINE_KERNEL double combine8(const Lanes8& s) {
    return ((s[0] + s[4]) + (s[1] + s[5])) + ((s[2] + s[6]) + (s[3] + s[7]));
}

// C (R x P) [+]= A (R x k) B (P x k)^T with 8 partial sums per element: term kk goes to
// partial sum kk mod 8
template <int R, int P>
INLINE_KERNEL void dot_tile(int k, const double* a, int lda, const double* b, int ldb,
                               double* c, int ldc, bool accumulate) {
    Lanes8 acc[R][P];
    for (int r = 0; r < R; ++r)
        for (int q = 0; q < P; ++q) acc[r][q] = Lanes8{0, 0, 0, 0, 0, 0, 0, 0};
    int kk = 0;
    for (; kk + 8 <= k; kk += 8) {
        Lanes8 av[R], bv[P];
        for (int r = 0; r < R; ++r) load8(&av[r], a + r * lda + kk);
        for (int q = 0; q < P; ++q) load8(&bv[q], b + q * ldb + kk);
        for (int r = 0; r < R; ++r)
            for (int q = 0; q < P; ++q) fma8(&acc[r][q], av[r], bv[q]);
    }
    // the last partial step from zero-padded copies
    if (kk < k) {
        double at[R][8], bt[P][8];
        for (int l = 0; l < 8; ++l) {
            for (int r = 0; r < R; ++r) at[r][l] = kk + l < k ? a[r * lda + kk + l] : 0.0;
            for (int q = 0; q < P; ++q) bt[q][l] = kk + l < k ? b[q * ldb + kk + l] : 0.0;
        }
        Lanes8 av[R], bv[P];
        for (int r = 0; r < R; ++r) load8(&av[r], at[r]);
        for (int q = 0; q < P; ++q) load8(&bv[q], bt[q]);
        for (int r = 0; r < R; ++r)
            for (int q = 0; q < P; ++q) fma8(&acc[r][q], av[r], bv[q]);
    }
    for (int r = 0; r < R; ++r)
        for (int q = 0; q < P; ++q) {
            const double s = combine8(acc[r][q]);
            c[r * ldc + q] = accumulate ? c[r * ldc + q] + s : s;
        }
}

// one block of R rows of C against columns [0, p_end) in tiles of 4, then 2, then 1
template <int R>
INLINE_KERNEL void dot_rows(int p_end, int k, const double* a, int lda, const double* b,
                               int ldb, double* c, int ldc, bool accumulate) {
    int q = 0;
    for (; q + 4 <= p_end; q += 4)
        dot_tile<R, 4>(k, a, lda, b + q * ldb, ldb, c + q, ldc, accumulate);
    for (; q + 2 <= p_end; q += 2)
        dot_tile<R, 2>(k, a, lda, b + q * ldb, ldb, c + q, ldc, accumulate);
    for (; q < p_end; ++q) dot_tile<R, 1>(k, a, lda, b + q * ldb, ldb, c + q, ldc, accumulate);
}

// C (m x p) [+]= A B^T
INLINE_KERNEL void dot_product(int m, int p, int k, const double* a, int lda, const double* b,
                                  int ldb, double* c, int ldc, bool accumulate) {
    int i = 0;
    for (; i + 4 <= m; i += 4)
        dot_rows<4>(p, k, a + i * lda, lda, b, ldb, c + i * ldc, ldc, accumulate);
    for (; i < m; ++i) dot_rows<1>(p, k, a + i * lda, lda, b, ldb, c + i * ldc, ldc, accumulate);
}

}  // namespace

VECTOR_CLONES
void dgemm_nn(int m, int p, int k, const double* A, int lda, const double* B, int ldb, double* C,
              int ldc, bool accumulate) {
    axpy_product(m, p, k, Part::full, A, lda, 1, B, ldb, C, ldc, accumulate);
}

VECTOR_CLONES
void dgemm_tn(int m, int p, int k, const double* A, int lda, const double* B, int ldb, double* C,
              int ldc, bool accumulate) {
    axpy_product(m, p, k, Part::full, A, 1, lda, B, ldb, C, ldc, accumulate);
}

VECTOR_CLONES
void dgemm_tn_upper(int m, int p, int k, const double* A, int lda, const double* B, int ldb,
                    double* C, int ldc, bool accumulate) {
    axpy_product(m, p, k, Part::c_upper, A, 1, lda, B, ldb, C, ldc, accumulate);
}

VECTOR_CLONES
void dgemm_nn_upper(int m, int p, int k, const double* A, int lda, const double* B, int ldb,
                    double* C, int ldc, bool accumulate) {
    axpy_product(m, p, k, Part::b_upper, A, lda, 1, B, ldb, C, ldc, accumulate);
}

VECTOR_CLONES
void dgemm_nt(int m, int p, int k, const double* A, int lda, const double* B, int ldb, double* C,
              int ldc, bool accumulate) {
    dot_product(m, p, k, A, lda, B, ldb, C, ldc, accumulate);
}

// out[q] = sum_kk a_q[kk] b_q[kk] for Q row pairs at once (independent accumulators), each with
// the partial sums and combination of dot_tile
template <int Q>
INLINE_KERNEL void dot_pairs(int k, const double* a, int lda, const double* b, int ldb,
                                double* out) {
    Lanes8 acc[Q];
    for (int q = 0; q < Q; ++q) acc[q] = Lanes8{0, 0, 0, 0, 0, 0, 0, 0};
    int kk = 0;
    for (; kk + 8 <= k; kk += 8)
        for (int q = 0; q < Q; ++q) {
            Lanes8 av, bv;
            load8(&av, a + q * lda + kk);
            load8(&bv, b + q * ldb + kk);
            fma8(&acc[q], av, bv);
        }
    if (kk < k)
        for (int q = 0; q < Q; ++q) {
            double at[8], bt[8];
            for (int l = 0; l < 8; ++l) {
                at[l] = kk + l < k ? a[q * lda + kk + l] : 0.0;
                bt[l] = kk + l < k ? b[q * ldb + kk + l] : 0.0;
            }
            Lanes8 av, bv;
            load8(&av, at);
            load8(&bv, bt);
            fma8(&acc[q], av, bv);
        }
    for (int q = 0; q < Q; ++q) out[q] = combine8(acc[q]);
}

VECTOR_CLONES
double ddot(int n, const double* a, const double* b) {
    double s = 0.0;
    dot_pairs<1>(n, a, n, b, n, &s);
    return s;
}

VECTOR_CLONES
void ddot_rows(int rows, int n, const double* A, int lda, const double* B, int ldb, double* out) {
    int r = 0;
    for (; r + 4 <= rows; r += 4) dot_pairs<4>(n, A + r * lda, lda, B + r * ldb, ldb, out + r);
    for (; r < rows; ++r) dot_pairs<1>(n, A + r * lda, lda, B + r * ldb, ldb, out + r);
}

VECTOR_CLONES
double dsum(int n, const double* a) {
    Lanes8 acc = {0, 0, 0, 0, 0, 0, 0, 0};
    int i = 0;
    for (; i + 8 <= n; i += 8) {
        Lanes8 v;
        load8(&v, a + i);
        acc += v;
    }
    for (int l = 0; i + l < n; ++l) acc[l] += a[i + l];
    return combine8(acc);
}
