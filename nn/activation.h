// Elementwise activations and their backward passes: ReLU, tanh, Mish (and none).
//
// Forward maps x (n) to y (n); y may be x (in place). Backward maps the output gradient dy (n)
// to the input gradient dx (n); dx may be dy (in place). ReLU and tanh backward need only the
// output y; Mish backward needs its slope Mish'(x), which the forward that keeps it leaves in
// place of x (activation_keeps_slope tells which):
//
//   activation_forward_keep_slope(Activation::mish, z, a, n);   // z becomes Mish'(z)
//   activation_backward(Activation::mish, z, a, da, dz, n);
//
// tanh is computed without libm (a polynomial near 0, one exponential elsewhere), branch free so
// that it vectorizes, within 1.4e-7 relative of the exact function.
// Mish(x) = x tanh(softplus(x)) with softplus(x) = x above 20 (torch's threshold). It is
// computed with one exponential, tanh(log(1 + e^x)) = w / (w + 2) where w = e^x (e^x + 2),
// using a branch-free exponential that vectorizes; the result is within a few float ulps of
// the exact function (and within 1e-35 absolute below x = -87, where both are ~0). Its slope
// comes from the same exponential and division, so keeping it costs the forward a few
// multiplies, and the backward is one multiply per element.
#pragma once

enum class Activation { none = 0, relu = 1, tanh = 2, mish = 3 };

// "none", "relu", "tanh", "mish"
const char* activation_name(Activation a);
// true when the backward needs the slope f'(x) that activation_forward_keep_slope keeps (Mish)
bool activation_keeps_slope(Activation a);

// y (n) = f(x (n))
void activation_forward(Activation a, const float* x, float* y, int n);
// as activation_forward, and when activation_keeps_slope(a) x (n) becomes f'(x) (then y must
// not be x)
void activation_forward_keep_slope(Activation a, float* x, float* y, int n);
// dx (n) = dy (n) * f'(x): slope (n) is what activation_forward_keep_slope left of x (read only
// when activation_keeps_slope), y (n) the forward output
void activation_backward(Activation a, const float* slope, const float* y, const float* dy,
                         float* dx, int n);

void relu_forward(const float* x, float* y, int n);
void relu_backward(const float* y, const float* dy, float* dx, int n);
void tanh_forward(const float* x, float* y, int n);
void tanh_backward(const float* y, const float* dy, float* dx, int n);
void mish_forward(const float* x, float* y, int n);
// y (n) = Mish(x) and slope (n) = Mish'(x), bit for bit the y of mish_forward; slope may be x
void mish_forward_slope(const float* x, float* y, float* slope, int n);
// dx (n) = dy (n) * slope (n)
void mish_backward(const float* slope, const float* dy, float* dx, int n);
