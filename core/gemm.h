// Dense float32 matrix products, row-major, the three forms a dense layer needs.
//
// Every matrix is (rows x cols) with a leading dimension ld >= cols (row r starts at p + r*ld).
// With accumulate = false, C is overwritten; with true, the product is added to C.
//
//   gemm_nn: C (m x n) = A (m x k) * B (k x n)          forward:  y = x W^T uses gemm_nt
//   gemm_nt: C (m x n) = A (m x k) * B^T, B (n x k)     backward: dx = dy W uses gemm_nn
//   gemm_tn: C (m x n) = A^T * B, A (k x m), B (k x n)  backward: dW += dy^T x uses gemm_tn
//
// gemm_* picks the fastest kernel for this CPU (AVX-512, AVX2 or portable), detected at run time,
// and splits large outputs over OpenMP threads by output tile. Within one kernel family every
// element of C is computed the same way whatever the shape around it: the sum over p in
// increasing order, one multiply-add per term (fused in the AVX families), in k blocks whose size
// depends on k alone, the blocks added to C in order. So a row computed alone has the same bits
// as the same row inside a batch, at any position, with any padding and any thread count.
// gemm_*_ref are the plain reference loops the fast kernels are tested against.
#pragma once

void gemm_nn(int m, int n, int k, const float* A, int lda, const float* B, int ldb, float* C,
             int ldc, bool accumulate);
void gemm_nt(int m, int n, int k, const float* A, int lda, const float* B, int ldb, float* C,
             int ldc, bool accumulate);
void gemm_tn(int m, int n, int k, const float* A, int lda, const float* B, int ldb, float* C,
             int ldc, bool accumulate);

void gemm_nn_ref(int m, int n, int k, const float* A, int lda, const float* B, int ldb, float* C,
                 int ldc, bool accumulate);
void gemm_nt_ref(int m, int n, int k, const float* A, int lda, const float* B, int ldb, float* C,
                 int ldc, bool accumulate);
void gemm_tn_ref(int m, int n, int k, const float* A, int lda, const float* B, int ldb, float* C,
                 int ldc, bool accumulate);

// which kernel family gemm_* uses: "avx512", "avx2" or "portable"
const char* gemm_kernel_name();
// whether this CPU can run a kernel family ("avx512", "avx2", "portable")
bool gemm_kernel_supported(const char* name);
// force a kernel family for every later call (tests and benchmarks); false if unsupported
bool gemm_force_kernel(const char* name);
