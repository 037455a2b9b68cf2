#include "nn/embedding.h"

#include <cassert>
#include <cmath>

void sinusoidal_embedding(const float* steps, int B, int dim, float* out) {
    assert(dim >= 4 && dim % 2 == 0);
    const int half = dim / 2;
    const double log_base = std::log(10000.0) / double(half - 1);
    for (int r = 0; r < B; ++r) {
        float* row = out + size_t(r) * dim;
        for (int j = 0; j < half; ++j) {
            const double angle = double(steps[r]) * std::exp(-double(j) * log_base);
            row[j] = float(std::sin(angle));
            row[half + j] = float(std::cos(angle));
        }
    }
}
