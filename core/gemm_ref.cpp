// Reference GEMM loops: plain, obviously correct, accumulating in float in k order.
#include "core/gemm.h"

void gemm_nn_ref(int m, int n, int k, const float* A, int lda, const float* B, int ldb, float* C,
                 int ldc, bool accumulate) {
    for (int i = 0; i < m; ++i)
        for (int j = 0; j < n; ++j) {
            float s = 0.0f;
            for (int p = 0; p < k; ++p) s += A[i * lda + p] * B[p * ldb + j];
            C[i * ldc + j] = accumulate ? C[i * ldc + j] + s : s;
        }
}

void gemm_nt_ref(int m, int n, int k, const float* A, int lda, const float* B, int ldb, float* C,
                 int ldc, bool accumulate) {
    for (int i = 0; i < m; ++i)
        for (int j = 0; j < n; ++j) {
            float s = 0.0f;
            for (int p = 0; p < k; ++p) s += A[i * lda + p] * B[j * ldb + p];
            C[i * ldc + j] = accumulate ? C[i * ldc + j] + s : s;
        }
}

void gemm_tn_ref(int m, int n, int k, const float* A, int lda, const float* B, int ldb, float* C,
                 int ldc, bool accumulate) {
    for (int i = 0; i < m; ++i)
        for (int j = 0; j < n; ++j) {
            float s = 0.0f;
            for (int p = 0; p < k; ++p) s += A[p * lda + i] * B[p * ldb + j];
            C[i * ldc + j] = accumulate ? C[i * ldc + j] + s : s;
        }
}
