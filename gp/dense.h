// Dense double-precision matrix products for the GP: the few forms the sparse GP needs.
//
// Row-major, leading dimension ld >= cols (row r of A starts at A + r * lda). With accumulate =
// false, C is overwritten; with true, the product is added to C.
//
//   dgemm_nn: C (m x p) = A (m x k) * B (k x p)
//   dgemm_tn: C (m x p) = A^T * B,    A (k x m), B (k x p)
//   dgemm_nt: C (m x p) = A * B^T,    A (m x k), B (p x k)
//   dgemm_nn_upper: dgemm_nn where B (k x p) is zero below its diagonal (B[r][j] = 0 for r > j),
//                   so those terms are skipped
//   dgemm_tn_upper: dgemm_tn for the elements of C on and above its diagonal (j >= i); elements
//                   below are left alone, except that tiles crossing the diagonal write their
//                   true values there
//   ddot, dsum: sums over n terms in a fixed order; ddot_rows: one ddot per row of two matrices
//
// The fast versions keep register tiles of C and are compiled per x86-64 level (see
// core/vector_clones.h). nn, tn and the upper forms add the terms of each element one fma at a
// time in increasing k, exactly like the *_ref loops, so they agree with them bit for bit (and a
// product split along k into accumulating calls equals the unsplit one); nt, the dots and dsum
// keep 8 interleaved partial sums (term j goes to sum j mod 8) combined in a fixed tree, so
// they are deterministic but differ from the plain loops by rounding.
//
//   dgemm_nn(n, m, d, X, d, Zt, m, K, m, false);   // K (n x m) = X (n x d) * Zt (d x m)
#pragma once

void dgemm_nn(int m, int p, int k, const double* A, int lda, const double* B, int ldb, double* C,
              int ldc, bool accumulate);
void dgemm_tn(int m, int p, int k, const double* A, int lda, const double* B, int ldb, double* C,
              int ldc, bool accumulate);
void dgemm_nt(int m, int p, int k, const double* A, int lda, const double* B, int ldb, double* C,
              int ldc, bool accumulate);
void dgemm_nn_upper(int m, int p, int k, const double* A, int lda, const double* B, int ldb,
                    double* C, int ldc, bool accumulate);
void dgemm_tn_upper(int m, int p, int k, const double* A, int lda, const double* B, int ldb,
                    double* C, int ldc, bool accumulate);

// sum_i a[i] b[i] and sum_i a[i], n terms
double ddot(int n, const double* a, const double* b);
double dsum(int n, const double* a);
// out[r] = ddot(n, A + r * lda, B + r * ldb) for r < rows (the same bits as ddot)
void ddot_rows(int rows, int n, const double* A, int lda, const double* B, int ldb, double* out);

// the plain triple loops the fast versions are tested against
void dgemm_nn_ref(int m, int p, int k, const double* A, int lda, const double* B, int ldb,
                  double* C, int ldc, bool accumulate);
void dgemm_tn_ref(int m, int p, int k, const double* A, int lda, const double* B, int ldb,
                  double* C, int ldc, bool accumulate);
void dgemm_nt_ref(int m, int p, int k, const double* A, int lda, const double* B, int ldb,
                  double* C, int ldc, bool accumulate);
