// The plain triple loops behind gp/dense.h (one fma per term, like the tiled kernels), the
// reference they are tested against.
#include "gp/dense.h"

#include <cmath>

void dgemm_nn_ref(int m, int p, int k, const double* A, int lda, const double* B, int ldb,
                  double* C, int ldc, bool accumulate) {
    for (int i = 0; i < m; ++i)
        for (int j = 0; j < p; ++j) {
            double s = accumulate ? C[i * ldc + j] : 0.0;
            for (int kk = 0; kk < k; ++kk) s = std::fma(A[i * lda + kk], B[kk * ldb + j], s);
            C[i * ldc + j] = s;
        }
}

void dgemm_tn_ref(int m, int p, int k, const double* A, int lda, const double* B, int ldb,
                  double* C, int ldc, bool accumulate) {
    for (int i = 0; i < m; ++i)
        for (int j = 0; j < p; ++j) {
            double s = accumulate ? C[i * ldc + j] : 0.0;
            for (int kk = 0; kk < k; ++kk) s = std::fma(A[kk * lda + i], B[kk * ldb + j], s);
            C[i * ldc + j] = s;
        }
}

void dgemm_nt_ref(int m, int p, int k, const double* A, int lda, const double* B, int ldb,
                  double* C, int ldc, bool accumulate) {
    for (int i = 0; i < m; ++i)
        for (int j = 0; j < p; ++j) {
            double s = 0.0;
            for (int kk = 0; kk < k; ++kk) s = std::fma(A[i * lda + kk], B[j * ldb + kk], s);
            C[i * ldc + j] = accumulate ? C[i * ldc + j] + s : s;
        }
}
