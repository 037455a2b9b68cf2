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
//
// One more family is never picked by default, only by gemm_force_kernel: "amx_bf16x3" runs the
// products on the AMX tile unit with each operand split into two bfloat16 numbers (about 16
// bits of it), 1.4-1.9x faster than AVX-512 at 300-wide layers, each term within 3 * 2^-16 of
// |a b| instead of float32's 2^-24 (see core/gemm_amx.cpp). The tile unit is slower at small
// products (3.5x at one column, at an 8-unit layer's output), so a product with m or n under 64
// or k under 24 runs the AVX-512 family instead, with its bits; gemm_kernel_name_for says which.
// Within each product the same determinism holds: each element computed the same way whatever
// the layout or thread count, and, among the products the tile unit runs, whatever the shape. A
// row computed alone (m = 1) has AVX-512 bits, not the bits of the same row in a batch of 64 or
// more.
//
// A one-column product (n = 1) runs vectorised over the rows of C, each element computed as above.
//
// The overloads with a GemmEpilogue also add a bias and apply a ReLU, a gate or a scale to each element
// in registers, before it is stored, instead of separate passes over C; an element gets the bits
// it would get from the plain product into a C holding the bias (accumulate = true), followed by
// the elementwise pass:
//
//   GemmEpilogue layer{b, nullptr, true};            // b: one bias per row of C, then the ReLU
//   gemm_nn(out, B, in, W, in, x_t, ldx, y_t, ldy, false, layer);   // y_t = relu(W x_t + b)
//   GemmEpilogue relu_backward{nullptr, nullptr, false, h_t, ld};
//   gemm_tn(in, B, out, W, in, dz_t, ld, dx_t, ld, false, relu_backward);
//       // dx_t = W^T dz_t where h_t > 0, else 0
//   GemmEpilogue slope_backward; slope_backward.scale = d_t; slope_backward.ld_scale = ld;
//   gemm_tn(in, B, out, W, in, dz_t, ld, dx_t, ld, false, slope_backward);   // dx_t = (W^T dz_t) * d_t
#pragma once

// the largest k block: a product with k <= this sums each element in one chain from zero (so a
// dedicated kernel elsewhere can reproduce its bits); a longer k runs in equal blocks of at most
// this many terms, the blocks added in order
constexpr int kGemmKBlockMax = 320;

// a bias (accumulate must then be false), then a ReLU, a gate or a scale; null / false: not applied
struct GemmEpilogue {
    const float* row_bias = nullptr;   // (m) C(i, j) = row_bias[i] + product
    const float* col_bias = nullptr;   // (n) C(i, j) = col_bias[j] + product
    bool relu = false;                 // then C(i, j) = C(i, j) > 0 ? C(i, j) : 0
    const float* gate = nullptr;       // (m x ld_gate) then C(i, j) = gate(i, j) > 0 ? C(i, j) : 0
    int ld_gate = 0;
    const float* scale = nullptr;      // (m x ld_scale) then C(i, j) = C(i, j) * scale(i, j)
    int ld_scale = 0;
};

void gemm_nn(int m, int n, int k, const float* A, int lda, const float* B, int ldb, float* C,
             int ldc, bool accumulate);
void gemm_nt(int m, int n, int k, const float* A, int lda, const float* B, int ldb, float* C,
             int ldc, bool accumulate);
void gemm_tn(int m, int n, int k, const float* A, int lda, const float* B, int ldb, float* C,
             int ldc, bool accumulate);

void gemm_nn(int m, int n, int k, const float* A, int lda, const float* B, int ldb, float* C,
             int ldc, bool accumulate, const GemmEpilogue& epilogue);
void gemm_nt(int m, int n, int k, const float* A, int lda, const float* B, int ldb, float* C,
             int ldc, bool accumulate, const GemmEpilogue& epilogue);
void gemm_tn(int m, int n, int k, const float* A, int lda, const float* B, int ldb, float* C,
             int ldc, bool accumulate, const GemmEpilogue& epilogue);

void gemm_nn_ref(int m, int n, int k, const float* A, int lda, const float* B, int ldb, float* C,
                 int ldc, bool accumulate);
void gemm_nt_ref(int m, int n, int k, const float* A, int lda, const float* B, int ldb, float* C,
                 int ldc, bool accumulate);
void gemm_tn_ref(int m, int n, int k, const float* A, int lda, const float* B, int ldb, float* C,
                 int ldc, bool accumulate);

// which kernel family gemm_* uses: "avx512", "avx2", "portable" or "amx_bf16x3"
const char* gemm_kernel_name();
// the family that computes a product of m x n x k: gemm_kernel_name(), except that under
// "amx_bf16x3" the small products run "avx512"
const char* gemm_kernel_name_for(int m, int n, int k);
// whether this CPU can run a kernel family ("avx512", "avx2", "portable"; "amx_bf16x3" where the
// CPU has AMX and Linux grants it)
bool gemm_kernel_supported(const char* name);
// force a kernel family for every later call (tests and benchmarks); false if unsupported
bool gemm_force_kernel(const char* name);
