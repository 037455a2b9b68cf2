// Elementwise activations and their backward passes: ReLU, tanh, Mish (and none).
//
// Forward maps x (n) to y (n); y may be x (in place). Backward maps the output gradient dy (n)
// to the input gradient dx (n); dx may be dy (in place). ReLU and tanh backward need only the
// output y; Mish backward needs the input x (activation_needs_input tells which):
//
//   activation_forward(Activation::mish, z, a, n);
//   activation_backward(Activation::mish, z, a, da, dz, n);
//
// tanh is computed without libm (a polynomial near 0, one exponential elsewhere), branch free so
// that it vectorizes, within 1.4e-7 relative of the exact function.
// Mish(x) = x tanh(softplus(x)) with softplus(x) = x above 20 (torch's threshold). It is
// computed with one exponential, tanh(log(1 + e^x)) = w / (w + 2) where w = e^x (e^x + 2),
// using a branch-free exponential that vectorizes; the result is within a few float ulps of
// the exact function (and within 1e-35 absolute below x = -87, where both are ~0).
#pragma once

enum class Activation { none = 0, relu = 1, tanh = 2, mish = 3 };

// "none", "relu", "tanh", "mish"
const char* activation_name(Activation a);
// true when the backward pass needs the pre-activation input (Mish), not only the output
bool activation_needs_input(Activation a);

// y (n) = f(x (n))
void activation_forward(Activation a, const float* x, float* y, int n);
// dx (n) = dy (n) * f'(x): x (n) is the forward input (read only when activation_needs_input),
// y (n) the forward output
void activation_backward(Activation a, const float* x, const float* y, const float* dy,
                         float* dx, int n);

void relu_forward(const float* x, float* y, int n);
void relu_backward(const float* y, const float* dy, float* dx, int n);
void tanh_forward(const float* x, float* y, int n);
void tanh_backward(const float* y, const float* dy, float* dx, int n);
void mish_forward(const float* x, float* y, int n);
void mish_backward(const float* x, const float* dy, float* dx, int n);
