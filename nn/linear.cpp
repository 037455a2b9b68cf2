#include "nn/linear.h"

#include <cstddef>

#include "core/gemm.h"

void linear_forward(const float* x, const float* W, const float* b, int B, int in, int out,
                    float* y) {
    // x W^T with the bias added in the product's epilogue (the bits of y preset to the bias and
    // x W^T added to it)
    GemmEpilogue bias;
    bias.col_bias = b;
    gemm_nt(B, out, in, x, in, W, in, y, out, false, bias);
}

void linear_backward(const float* dy, const float* x, const float* W, int B, int in, int out,
                     float* dx, float* dW, float* db) {
    if (dx) gemm_nn(B, in, out, dy, out, W, in, dx, in, false);
    if (dW) {
        gemm_tn(out, in, B, dy, out, x, in, dW, in, true);
        // bias gradient: column sums of dy, row by row so the inner loop is contiguous
        for (int r = 0; r < B; ++r) {
            const float* row = dy + size_t(r) * out;
            for (int j = 0; j < out; ++j) db[j] += row[j];
        }
    }
}
