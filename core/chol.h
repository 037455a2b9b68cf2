// Dense double-precision Cholesky factorisation, triangular solves and log-determinant.
//
// Matrices are row-major with a leading dimension (row stride) ld >= cols: element (i, j) of A
// is A[i * lda + j]. A factor L is lower triangular: the solves read only its lower triangle
// (with the diagonal); the factorisation reads only the lower triangle of A and leaves L^T in
// the strict upper triangle (its workspace).
//
//   chol_factor(A, n, n);                    // A (n x n) now holds L below, L^T above
//   chol_solve(A, n, n, x);                  // x := A^-1 x
//   CholJitterInfo info;
//   if (!chol_factor_jitter(K, n, n, L, n, 1e-8, 1e-2, &info, &err)) ...   // K untouched
//
// Nothing here allocates. The factor and the matrix solves (many right-hand sides) are the
// hot kernels of the sparse GP and are compiled for x86-64-v4 (AVX-512), v3 (AVX2 + FMA) and
// baseline (picked when the program loads); each element is computed by the same correctly
// rounded fused multiply-adds in the same order on every path, so the results agree bit for bit
// (a matrix solve's columns also equal each other's whatever their panel; the single-vector
// solves sum in another order and differ from them by rounding).
#pragma once
#include <string>

// Factors the symmetric positive-definite A (n x n, lda) in place: its lower triangle becomes L
// with A = L L^T and its strict upper triangle L^T (only the lower triangle of A is read).
// Returns -1 on success, otherwise the index of the first pivot that is not positive (columns
// before it hold their factor) and its value in *pivot when pivot is non-null.
int chol_factor(double* A, int n, int lda, double* pivot = nullptr);

// what chol_factor_jitter did
struct CholJitterInfo {
    double jitter = 0.0;        // jitter of the last attempt (the one that succeeded, on success)
    int attempts = 0;           // factorisations tried
    int failed_pivot = -1;      // last failure: row of the non-positive pivot, -1 if none
    double pivot_value = 0.0;   // last failure: that pivot's value
};

// L (n x n, ldl) := chol(A + jitter I) for jitter = jitter_start, 10 jitter_start, ... while
// jitter <= jitter_max (jitter_start > 0), stopping at the first success (L^T above, as for
// chol_factor). A (n x n, lda) is not modified (only its lower triangle is read). On failure
// returns false with *error naming the failed pivot, its value and the last jitter; info
// (optional) is filled either way.
bool chol_factor_jitter(const double* A, int n, int lda, double* L, int ldl, double jitter_start,
                        double jitter_max, CholJitterInfo* info, std::string* error);

// x (n) := L^-1 x, L (n x n, ldl) lower triangular
void tri_solve_l(const double* L, int n, int ldl, double* x);
// x (n) := L^-T x
void tri_solve_lt(const double* L, int n, int ldl, double* x);
// x (n) := (L L^T)^-1 x
void chol_solve(const double* L, int n, int ldl, double* x);

// B (n x m, ldb) := L^-1 B, i.e. solves L X = B for m right-hand-side columns
void tri_solve_l_mat(const double* L, int n, int ldl, double* B, int m, int ldb);
// X (n x m, ldx) := L^-1 (scale B), B (n x m, ldb) left as it is (X must not overlap B); the
// same bits as scaling a copy of B and solving it in place
void tri_solve_l_mat_from(const double* L, int n, int ldl, double scale, const double* B,
                          int ldb, double* X, int m, int ldx);
// B (n x m, ldb) := L^-T B, i.e. solves L^T X = B
void tri_solve_lt_mat(const double* L, int n, int ldl, double* B, int m, int ldb);

// log det(L L^T) = 2 sum_i log L_ii
double chol_logdet(const double* L, int n, int ldl);
