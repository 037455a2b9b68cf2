// Sinusoidal step embedding: hand-computed values for dim 16 (half 8, freq_j = 10000^(-j/7)),
// then every entry of several dims against an independent double computation with pow.
#include <cmath>
#include <vector>

#include "nn/embedding.h"
#include "tests/check.h"

int main() {
    // dim 16 at steps 0, 1, 3: freq_0 = 1, freq_1 = 10000^(-1/7) = 0.268269580, freq_7 = 1e-4
    {
        const float steps[3] = {0.0f, 1.0f, 3.0f};
        float e[3 * 16];
        sinusoidal_embedding(steps, 3, 16, e);
        // step 0: sin 0 = 0, cos 0 = 1 everywhere
        for (int j = 0; j < 8; ++j) {
            CHECK(e[j] == 0.0f);
            CHECK(e[8 + j] == 1.0f);
        }
        const float* one = e + 16;
        CHECK_NEAR(one[0], 0.841470985, 1e-7);       // sin(1)
        CHECK_NEAR(one[8], 0.540302306, 1e-7);       // cos(1)
        CHECK_NEAR(one[1], 0.265063309, 1e-7);       // sin(0.268269580)
        CHECK_NEAR(one[9], 0.964231011, 1e-7);       // cos(0.268269580)
        CHECK_NEAR(one[7], 9.99999998e-05, 4e-12);   // sin(1e-4); float ulp there 7.3e-12
        CHECK_NEAR(one[15], 0.999999995, 1e-7);      // cos(1e-4)
        const float* three = e + 32;
        CHECK_NEAR(three[0], 0.141120008, 1e-7);     // sin(3)
        CHECK_NEAR(three[8], -0.989992497, 1e-7);    // cos(3)
        CHECK_NEAR(three[1], 0.720698064, 1e-7);     // sin(0.804808739)
        CHECK_NEAR(three[9], 0.693249089, 1e-7);     // cos(0.804808739)
        CHECK_NEAR(three[7], 2.99999995e-04, 2e-11); // sin(3e-4); float ulp 2.9e-11
    }
    // every entry for several dims and steps (including fractional ones)
    for (int dim : {4, 8, 16, 32}) {
        const int half = dim / 2;
        const std::vector<float> steps = {0.0f, 1.0f, 2.0f, 4.0f, 0.5f, 99.0f};
        std::vector<float> e(steps.size() * size_t(dim));
        sinusoidal_embedding(steps.data(), int(steps.size()), dim, e.data());
        for (size_t r = 0; r < steps.size(); ++r)
            for (int j = 0; j < half; ++j) {
                const double freq = std::pow(10000.0, -double(j) / double(half - 1));
                const double angle = double(steps[r]) * freq;
                CHECK_NEAR(e[r * dim + j], std::sin(angle), 1e-7);
                CHECK_NEAR(e[r * dim + half + j], std::cos(angle), 1e-7);
            }
    }
    std::printf("nn embedding ok\n");
    return 0;
}
