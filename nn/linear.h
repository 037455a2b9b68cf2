// Dense layer y = x W^T + b, forward and backward, on raw buffers (llm.c style).
//
// W is (out x in) row-major, as torch.nn.Linear stores it. The backward pass adds (+=) into
// the parameter gradients, so gradients of several calls accumulate until zeroed.
//
//   linear_forward(x, W, b, B, in, out, y);
//   linear_backward(dy, x, W, B, in, out, dx, dW, db);   // dx, or dW and db, may be null
#pragma once

// y (B x out) = x (B x in) W^T + b;  W (out x in), b (out)
void linear_forward(const float* x, const float* W, const float* b, int B, int in, int out,
                    float* y);

// given dy (B x out) and the forward input x (B x in):
//   dx (B x in) = dy W                 (written, skipped when dx is null)
//   dW (out x in) += dy^T x, db (out) += column sums of dy   (skipped when dW is null)
void linear_backward(const float* dy, const float* x, const float* W, int B, int in, int out,
                     float* dx, float* dW, float* db);
