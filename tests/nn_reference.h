// Shared by the nn tests: double-precision references (activations, an Mlp forward written
// independently of nn/ with plain loops, reading only the layer layout), central differences
// and random inputs.
#pragma once
#include <cmath>
#include <vector>

#include "core/rng.h"
#include "nn/activation.h"
#include "nn/mlp.h"

// n floats uniform in [-scale, scale)
inline std::vector<float> random_floats(size_t n, float scale, Rng* rng) {
    std::vector<float> v(n);
    for (float& x : v) x = scale * rng->uniform(-1.0f, 1.0f);
    return v;
}

// f(z) in double; Mish with torch's softplus threshold 20
inline double ref_activation(Activation a, double z) {
    switch (a) {
        case Activation::none: return z;
        case Activation::relu: return z > 0.0 ? z : 0.0;
        case Activation::tanh: return std::tanh(z);
        case Activation::mish: return z * std::tanh(z > 20.0 ? z : std::log1p(std::exp(z)));
    }
    return 0.0;
}

// y (B x out) of net for x (B x in); params in the store layout
inline std::vector<double> ref_mlp_forward(const Mlp& net, const std::vector<double>& params,
                                           const std::vector<double>& x, int B) {
    std::vector<double> h = x;
    for (int l = 0; l < net.layer_count(); ++l) {
        const MlpLayer& L = net.layer(l);
        std::vector<double> next(size_t(B) * L.out);
        for (int r = 0; r < B; ++r)
            for (int o = 0; o < L.out; ++o) {
                double z = params[size_t(L.bias + o)];
                for (int i = 0; i < L.in; ++i)
                    z += params[size_t(L.weight + o * L.in + i)] * h[size_t(r * L.in + i)];
                next[size_t(r * L.out + o)] = ref_activation(net.activation(l), z);
            }
        h = next;
    }
    return h;
}

// sum_i w_i y_i: the scalar whose gradient the tests check (dy = w)
inline double weighted_sum(const std::vector<double>& y, const std::vector<double>& w) {
    double s = 0.0;
    for (size_t i = 0; i < y.size(); ++i) s += w[i] * y[i];
    return s;
}

// (f(v + h) - f(v - h)) / 2h for the entry v, restored afterwards
template <class F>
double central_difference(double* v, double h, F f) {
    const double saved = *v;
    *v = saved + h;
    const double plus = f();
    *v = saved - h;
    const double minus = f();
    *v = saved;
    return (plus - minus) / (2.0 * h);
}

inline std::vector<double> to_double(const float* p, size_t n) {
    return std::vector<double>(p, p + n);
}
