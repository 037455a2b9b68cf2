// Dense layers for acting, on weights transposed once: y = x W^T + b (nn/linear.h's forward)
// with W^T stored (in x ld), so that a batch-1 call streams the weights row by row instead of
// repacking them, as gemm_nt does on every call.
//
// Every row of y has the bits linear_forward gives it (with the gemm kernel family in use,
// core/gemm.h): the sum over the inputs in increasing order, one multiply-add per term from
// zero, then added to the bias. One batch-1 row that gemm computes with the AVX-512 family (as
// gemm_kernel_name_for says; under "amx_bf16x3" too), with in <= kGemmKBlockMax (one k block of
// gemm, core/gemm.h), runs a dedicated kernel, 16 outputs per register and up to 256 outputs per
// pass over the inputs; every other call is gemm_nn on the transposed weights (read in place: no
// pack buffer, so no allocation).
//
//   std::vector<float> wt(size_t(in) * out);
//   transpose_weights(W, out, in, wt.data(), out);                       // once per weight change
//   packed_linear_forward(x, wt.data(), out, b, 1, in, out, y);         // y (1 x out)
#pragma once

// Wt (in x ldw), Wt[p * ldw + j] = W[j * in + p], of W (out x in) row-major; ldw >= out
void transpose_weights(const float* W, int out, int in, float* Wt, int ldw);

// y (B x out) = x (B x in) W^T + b, from Wt (in x ldw) = W^T and b (out)
void packed_linear_forward(const float* x, const float* Wt, int ldw, const float* b, int B, int in,
                           int out, float* y);
