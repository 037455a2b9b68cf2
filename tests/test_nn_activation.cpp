// Activations: forward against double references over a sweep (with Mish's threshold and far
// tails), backward against central differences of the double references, in-place calls, and
// the exact values torch gives at the edges (ReLU'(0) = 0, Mish = x and Mish' = 1 above 20);
// NaN, the sign of zero and oddness of tanh.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/rng.h"
#include "nn/activation.h"
#include "tests/check.h"
#include "tests/nn_reference.h"

namespace {

const Activation kAll[] = {Activation::none, Activation::relu, Activation::tanh,
                           Activation::mish};

// inputs: a dense sweep of [-30, 30], random points, and the edges of Mish's range
std::vector<float> test_inputs() {
    std::vector<float> x;
    for (int i = -3000; i <= 3000; ++i) x.push_back(float(i) * 0.01f);
    Rng rng(5);
    for (int i = 0; i < 2000; ++i) x.push_back(rng.normal() * 4.0f);
    const float edges[] = {0.0f,   -0.0f,  1e-20f, -1e-20f, 19.99f, 20.0f,  20.01f,  25.0f,
                           1e4f,   1e30f,  -86.9f, -87.0f,  -87.1f, -88.0f, -100.0f, -1e4f,
                           -1e30f, 1e-3f,  -1e-3f, 3.4e38f, -3.4e38f};
    for (float e : edges) x.push_back(e);
    return x;
}

// d f / d z by a central difference of the double reference, away from kinks
double ref_slope(Activation a, double z) {
    const double h = 1e-5 * (1.0 + std::fabs(z));
    return (ref_activation(a, z + h) - ref_activation(a, z - h)) / (2.0 * h);
}

}  // namespace

int main() {
    const std::vector<float> x = test_inputs();
    const int n = int(x.size());
    Rng rng(7);
    std::vector<float> dy(x.size());
    for (float& g : dy) g = rng.uniform(-2.0f, 2.0f);

    for (Activation a : kAll) {
        // forward: relu and none exact; tanh and Mish within a few float ulps (relative 4e-7)
        // plus 1e-35 absolute for Mish below -87 where the exact value is a tiny negative
        std::vector<float> y(x.size());
        activation_forward(a, x.data(), y.data(), n);
        for (int i = 0; i < n; ++i) {
            const double want = ref_activation(a, x[i]);
            if (a == Activation::none || a == Activation::relu) {
                CHECK(y[i] == float(want));
            } else {
                CHECK_NEAR(y[i], want, 4e-7 * std::fabs(want) + 1e-35);
            }
        }
        // in place gives the same bits
        std::vector<float> inplace = x;
        activation_forward(a, inplace.data(), inplace.data(), n);
        for (int i = 0; i < n; ++i)
            CHECK(inplace[i] == y[i] || (std::isnan(y[i]) && std::isnan(inplace[i])));

        // the forward that keeps the slope gives the same outputs, and leaves x alone unless
        // the backward needs the slope
        std::vector<float> slope = x, y_kept(x.size());
        activation_forward_keep_slope(a, slope.data(), y_kept.data(), n);
        for (int i = 0; i < n; ++i) {
            CHECK(y_kept[i] == y[i] || (std::isnan(y[i]) && std::isnan(y_kept[i])));
            if (!activation_keeps_slope(a)) CHECK(slope[i] == x[i] || std::isnan(x[i]));
        }

        // backward: dx = dy f'(x) against central differences away from the kinks (ReLU at 0,
        // Mish's threshold at 20), where f'' is bounded: the difference is good to ~1e-9
        std::vector<float> dx(x.size());
        activation_backward(a, slope.data(), y.data(), dy.data(), dx.data(), n);
        for (int i = 0; i < n; ++i) {
            const double z = x[i];
            if (std::fabs(z) > 1e4 || std::fabs(z) < 1e-4 || std::fabs(z - 20.0) < 1e-3) continue;
            const double want = dy[i] * ref_slope(a, z);
            CHECK_NEAR(dx[i], want, 2e-6 * std::fabs(dy[i]) + 1e-30);
        }
        // in place (dx = dy) gives the same bits
        std::vector<float> g = dy;
        activation_backward(a, slope.data(), y.data(), g.data(), g.data(), n);
        for (int i = 0; i < n; ++i) CHECK(g[i] == dx[i]);
    }

    // exact edge values
    {
        const float z[] = {0.0f, 25.0f, 1e30f, 20.5f, -200.0f, -1e30f};
        float y[6], d[6], ones[6] = {1, 1, 1, 1, 1, 1};
        relu_forward(z, y, 1);
        relu_backward(y, ones, d, 1);
        CHECK(y[0] == 0.0f && d[0] == 0.0f);   // torch: ReLU'(0) = 0
        float s[6];
        mish_forward_slope(z, y, s, 6);
        mish_backward(s, ones, d, 6);
        CHECK(y[0] == 0.0f);
        for (int i = 1; i < 4; ++i) CHECK(y[i] == z[i] && d[i] == 1.0f);
        for (int i = 4; i < 6; ++i)
            CHECK(y[i] <= 0.0f && y[i] > -1e-35f && std::fabs(d[i]) < 1e-35f);
        CHECK_NEAR(d[0], 0.6, 1e-7);   // Mish'(0) = tanh(ln 2) = 0.6
        tanh_forward(z, y, 2);
        CHECK(y[0] == 0.0f && y[1] == 1.0f);
    }
    // Mish and tanh pass NaN through; tanh keeps the sign of zero and is odd
    {
        const float z = std::numeric_limits<float>::quiet_NaN();
        float y = 0.0f;
        mish_forward(&z, &y, 1);
        CHECK(std::isnan(y));
        tanh_forward(&z, &y, 1);
        CHECK(std::isnan(y));
        const float zeros[2] = {0.0f, -0.0f};
        float t[2];
        tanh_forward(zeros, t, 2);
        CHECK(t[0] == 0.0f && !std::signbit(t[0]) && t[1] == 0.0f && std::signbit(t[1]));
        for (const float v : x) {
            const float pm[2] = {v, -v};
            tanh_forward(pm, t, 2);
            CHECK(t[1] == -t[0]);
        }
    }
    // names and which backward needs the slope
    CHECK(std::string(activation_name(Activation::mish)) == "mish");
    CHECK(std::string(activation_name(Activation::relu)) == "relu");
    CHECK(activation_keeps_slope(Activation::mish));
    CHECK(!activation_keeps_slope(Activation::relu) && !activation_keeps_slope(Activation::tanh));
    std::printf("nn activation ok\n");
    return 0;
}
