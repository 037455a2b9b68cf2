#include "nn/init.h"

#include <cmath>

void init_linear_default(float* W, float* b, int in, int out, Rng* rng) {
    const float bound = float(1.0 / std::sqrt(double(in)));
    for (int i = 0; i < out * in; ++i) W[i] = rng->uniform(-bound, bound);
    for (int j = 0; j < out; ++j) b[j] = rng->uniform(-bound, bound);
}
