// PyTorch default Linear init: bounds 1/sqrt(fan_in) for W and b, uniform moments, every layer
// of an Mlp with its own fan-in, and determinism (same seed -> same bits; other seed differs).
#include <cmath>
#include <vector>

#include "core/rng.h"
#include "nn/init.h"
#include "nn/mlp.h"
#include "tests/check.h"

int main() {
    // one layer, in 300, out 200: 60000 weights uniform in [-b, b), b = 1/sqrt(300)
    {
        const int in = 300, out = 200;
        std::vector<float> W(size_t(in) * out), b(static_cast<size_t>(out));
        Rng rng(1);
        init_linear_default(W.data(), b.data(), in, out, &rng);
        const double bound = 1.0 / std::sqrt(300.0);
        double sum = 0.0, sum2 = 0.0, lo = 1.0, hi = -1.0;
        for (float w : W) {
            CHECK(w >= -bound && w < bound);
            sum += w;
            sum2 += double(w) * w;
            lo = w < lo ? w : lo;
            hi = w > hi ? w : hi;
        }
        for (float v : b) CHECK(v >= -bound && v < bound);
        // mean 0 and variance b^2 / 3, within 6 standard errors
        const double n = double(W.size());
        const double var = bound * bound / 3.0;
        CHECK_NEAR(sum / n, 0.0, 6.0 * std::sqrt(var / n));
        CHECK_NEAR(sum2 / n, var, 6.0 * var * std::sqrt(0.8 / n));   // var(w^2) = 4/5 var^2
        // the range is filled
        CHECK(lo < -0.99 * bound && hi > 0.99 * bound);
    }
    // an Mlp: each layer bounded by its own fan-in; same seed -> same bits; other seed differs
    {
        ParamStore s1, s2, s3;
        const std::vector<int> sizes = {4, 100, 9};
        Mlp n1(sizes, Activation::relu, Activation::none, &s1);
        Mlp n2(sizes, Activation::relu, Activation::none, &s2);
        Mlp n3(sizes, Activation::relu, Activation::none, &s3);
        Rng r1(42), r2(42), r3(43);
        n1.init_default(s1.values(), &r1);
        n2.init_default(s2.values(), &r2);
        n3.init_default(s3.values(), &r3);
        bool differs = false;
        for (int i = 0; i < s1.size(); ++i) {
            CHECK(s1.values()[i] == s2.values()[i]);
            differs |= s1.values()[i] != s3.values()[i];
        }
        CHECK(differs);
        for (int l = 0; l < n1.layer_count(); ++l) {
            const MlpLayer& L = n1.layer(l);
            const double bound = 1.0 / std::sqrt(double(L.in));
            double top = 0.0;
            for (int i = 0; i < L.out * L.in; ++i) {
                const double w = std::fabs(s1.values()[L.weight + i]);
                CHECK(w <= bound);
                top = w > top ? w : top;
            }
            for (int j = 0; j < L.out; ++j) CHECK(std::fabs(s1.values()[L.bias + j]) <= bound);
            CHECK(top > 0.9 * bound);   // layer 0 (bound 0.5) is not held to layer 1's 0.1
        }
        // gradients are not touched by init
        for (int i = 0; i < s1.size(); ++i) CHECK(s1.grads()[i] == 0.0f);
    }
    std::printf("nn init ok\n");
    return 0;
}
