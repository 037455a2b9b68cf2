#include "nn/loss.h"

#include <cmath>

float mse_loss(const float* pred, const float* target, int n, float* grad) {
    double sum = 0.0;
    const float scale = float(2.0 / double(n));
    for (int i = 0; i < n; ++i) {
        const float d = pred[i] - target[i];
        sum += double(d) * double(d);
        if (grad) grad[i] = scale * d;
    }
    return float(sum / double(n));
}

float huber_loss(const float* pred, const float* target, int n, float delta, float* grad) {
    double sum = 0.0;
    const float inv_n = float(1.0 / double(n));
    for (int i = 0; i < n; ++i) {
        const float d = pred[i] - target[i];
        const float a = std::fabs(d);
        if (a < delta) {
            sum += 0.5 * double(d) * double(d);
        } else {
            sum += double(delta) * (double(a) - 0.5 * double(delta));
        }
        if (grad) {
            const float clipped = d > delta ? delta : (d < -delta ? -delta : d);
            grad[i] = clipped * inv_n;
        }
    }
    return float(sum / double(n));
}
