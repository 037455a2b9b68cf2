#include "nn/activation.h"

#include <cmath>
#include <cstdint>
#include <cstring>

#include "core/vector_clones.h"

namespace {

// e^x for x in [-87, 20], branch free so loops over it vectorize: x = k ln2 + r with
// |r| <= ln2 / 2, e^r by a polynomial, times 2^k built in the exponent bits. Adding 1.5 * 2^23
// rounds x log2(e) to the integer k (to nearest, the default mode) and leaves k in the low bits
// of the sum, so k costs two additions and no conversions. ln2 is split so that k * ln2_hi is
// exact for |k| < 256. The polynomial is 1 + r + r^2 q(r), q of degree 4 least-squares fitted
// to (e^r - 1 - r) / r^2 at 4000 Chebyshev nodes of [-ln2 / 2, ln2 / 2], weighted for e^r's
// relative error: 3.8e-9 in exact arithmetic with these float coefficients, 8.3e-8 (0.7 ulp)
// evaluated in float.
inline float exp_bounded(float x) {
    const float log2e = 1.44269504088896341f;
    const float ln2_hi = 0.693145751953125f;
    const float ln2_lo = 1.428606765330187e-06f;
    const float round_shift = 12582912.0f;   // 1.5 * 2^23
    const float shifted = x * log2e + round_shift;
    const float kf = shifted - round_shift;
    const float r = (x - kf * ln2_hi) - kf * ln2_lo;
    float p = 1.375138178e-03f;
    p = p * r + 8.368923329e-03f;
    p = p * r + 4.166953266e-02f;
    p = p * r + 1.666651815e-01f;
    p = p * r + 4.999998808e-01f;
    p = p * r + 1.0f;
    p = p * r + 1.0f;
    // the low 9 bits of shifted's bits are k mod 512, so (bits + 127) << 23 is 2^k's float for
    // k in [-126, 127]
    uint32_t bits;
    std::memcpy(&bits, &shifted, sizeof bits);
    bits = (bits + 127u) << 23;
    float scale;
    std::memcpy(&scale, &bits, sizeof scale);
    return p * scale;
}

// tanh(a) for a = |x| < 0.625: the odd polynomial a + a^3 P(a^2) of Cephes' tanhf
inline float tanh_small(float a) {
    const float z = a * a;
    float p = -5.70498872745e-3f;
    p = p * z + 2.06390887954e-2f;
    p = p * z - 5.37397155531e-2f;
    p = p * z + 1.33314422036e-1f;
    p = p * z - 3.33332819422e-1f;
    return a + a * (z * p);
}

// above this 2|x| the exponential of tanh is clamped (tanh is 1 in float there)
constexpr float kTanhTwiceMax = 20.0f;

// softplus threshold: above it softplus(x) = x and Mish(x) = x (torch's default)
constexpr float kMishThreshold = 20.0f;
// below it e^x would leave the normal floats; Mish is within 1e-35 of 0 there
constexpr float kMishLow = -87.0f;

// Mish and tanh work on blocks whose clamped inputs are staged in a small buffer: clamping in
// the same loop as the arithmetic lets gcc fold the constant bounds into separate branches, and
// a loop with branches around float operations (which may trap) is not vectorized.
constexpr int kStagedBlock = 256;

// c (n) = x (n) clamped to [kMishLow, kMishThreshold]; NaN becomes kMishLow, so the exponential
// always gets a number (the forward result still carries the NaN through x)
void mish_clamp(const float* x, float* c, int n) {
    for (int i = 0; i < n; ++i) {
        const float v = x[i];
        c[i] = v > kMishLow ? (v < kMishThreshold ? v : kMishThreshold) : kMishLow;
    }
}

}  // namespace

const char* activation_name(Activation a) {
    switch (a) {
        case Activation::none: return "none";
        case Activation::relu: return "relu";
        case Activation::tanh: return "tanh";
        case Activation::mish: return "mish";
    }
    return "unknown";
}

bool activation_keeps_slope(Activation a) { return a == Activation::mish; }

void activation_forward(Activation a, const float* x, float* y, int n) {
    switch (a) {
        case Activation::none:
            if (y != x) std::memmove(y, x, size_t(n) * sizeof(float));
            break;
        case Activation::relu: relu_forward(x, y, n); break;
        case Activation::tanh: tanh_forward(x, y, n); break;
        case Activation::mish: mish_forward(x, y, n); break;
    }
}

void activation_forward_keep_slope(Activation a, float* x, float* y, int n) {
    if (activation_keeps_slope(a))
        mish_forward_slope(x, y, x, n);
    else
        activation_forward(a, x, y, n);
}

void activation_backward(Activation a, const float* slope, const float* y, const float* dy,
                         float* dx, int n) {
    switch (a) {
        case Activation::none:
            if (dx != dy) std::memmove(dx, dy, size_t(n) * sizeof(float));
            break;
        case Activation::relu: relu_backward(y, dy, dx, n); break;
        case Activation::tanh: tanh_backward(y, dy, dx, n); break;
        case Activation::mish: mish_backward(slope, dy, dx, n); break;
    }
}

void relu_forward(const float* x, float* y, int n) {
    for (int i = 0; i < n; ++i) y[i] = x[i] > 0.0f ? x[i] : 0.0f;
}

void relu_backward(const float* y, const float* dy, float* dx, int n) {
    for (int i = 0; i < n; ++i) {
        const float g = dy[i];   // read unconditionally so the loop vectorizes
        dx[i] = y[i] > 0.0f ? g : 0.0f;
    }
}

VECTOR_CLONES void tanh_forward(const float* x, float* y, int n) {
    // per block, in loops without branches: the polynomial for small |x| and c = 2|x| clamped;
    // 1 - 2 / (e^c + 1) for the others; then the one that applies, with the sign of x (so
    // tanh(-0) = -0), NaN passed through. Within 1.4e-7 relative (1.3 ulp) of the exact tanh.
    float c[kStagedBlock];       // (block) clamped 2|x|, then tanh there
    float small[kStagedBlock];   // (block) the polynomial at |x|
    for (int i0 = 0; i0 < n; i0 += kStagedBlock) {
        const int len = n - i0 < kStagedBlock ? n - i0 : kStagedBlock;
        for (int j = 0; j < len; ++j) {
            const float a = std::fabs(x[i0 + j]);
            const float twice = a * 2.0f;
            c[j] = twice < kTanhTwiceMax ? twice : kTanhTwiceMax;
            small[j] = tanh_small(a);
        }
        for (int j = 0; j < len; ++j) c[j] = 1.0f - 2.0f / (exp_bounded(c[j]) + 1.0f);
        for (int j = 0; j < len; ++j) {
            const float v = x[i0 + j];
            const float t = std::copysign(std::fabs(v) < 0.625f ? small[j] : c[j], v);
            y[i0 + j] = v != v ? v : t;
        }
    }
}

void tanh_backward(const float* y, const float* dy, float* dx, int n) {
    for (int i = 0; i < n; ++i) dx[i] = dy[i] * (1.0f - y[i] * y[i]);
}

namespace {

// Mish at a clamped input c: y = x t with t = tanh(softplus(c)) = w / (w + 2), w = e (e + 2),
// e = e^c; and Mish'(c) = t + c sigmoid(c) (1 - t^2) with sigmoid = e / (1 + e) and
// 1 - t^2 = 4 (e + 1)^2 / (w + 2)^2, so Mish'(c) = t + c 4 e (e + 1) / (w + 2)^2. One
// exponential and one division give both; above the threshold t and the slope are exactly 1.
struct MishAt {
    float t;
    float slope;
};
INLINE_KERNEL MishAt mish_at(float c) {
    const float e = exp_bounded(c);
    const float w = e * (e + 2.0f);
    const float inv = 1.0f / (w + 2.0f);
    const float t = w * inv;
    return {t, t + c * (4.0f * e * (e + 1.0f)) * (inv * inv)};
}

// per block: clamp x to [kMishLow, kMishThreshold], then y = x t with t at the clamped x (y = x
// above the threshold; below kMishLow y = kMishLow t, within 1e-35 of 0); with kKeepSlope the
// slopes wait in a block of their own until x's block is read, so slope may be x
template <bool kKeepSlope>
INLINE_KERNEL void mish_blocks(const float* x, float* y, float* slope, int n) {
    float c[kStagedBlock];   // (block) clamped inputs
    float d[kStagedBlock];   // (block) Mish' there (only with kKeepSlope)
    for (int i0 = 0; i0 < n; i0 += kStagedBlock) {
        const int len = n - i0 < kStagedBlock ? n - i0 : kStagedBlock;
        mish_clamp(x + i0, c, len);
        for (int j = 0; j < len; ++j) {
            const float v = x[i0 + j];
            const MishAt m = mish_at(c[j]);
            y[i0 + j] = (v < c[j] ? c[j] : v) * m.t;
            if (kKeepSlope) d[j] = m.slope;
        }
        if (kKeepSlope)
            for (int j = 0; j < len; ++j) slope[i0 + j] = d[j];
    }
}

}  // namespace

VECTOR_CLONES void mish_forward(const float* x, float* y, int n) { mish_blocks<false>(x, y, nullptr, n); }

VECTOR_CLONES void mish_forward_slope(const float* x, float* y, float* slope, int n) {
    mish_blocks<true>(x, y, slope, n);
}

void mish_backward(const float* slope, const float* dy, float* dx, int n) {
    for (int i = 0; i < n; ++i) dx[i] = dy[i] * slope[i];
}
