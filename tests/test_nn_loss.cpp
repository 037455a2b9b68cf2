// MSE and Huber losses: hand-computed values and gradients (Huber on both sides of the kink and
// exactly at it, delta 1 and 0.5), then central differences of the float losses themselves.
#include <cmath>
#include <vector>

#include "core/rng.h"
#include "nn/loss.h"
#include "tests/check.h"

namespace {

// central difference of loss(pred) in pred[i]; the losses are quadratic or linear on each side
// of a kink, so a step that stays on one side gives the derivative up to rounding
template <class F>
double loss_slope(std::vector<float>* pred, int i, float h, F loss) {
    const float saved = (*pred)[size_t(i)];
    (*pred)[size_t(i)] = saved + h;
    const double plus = loss();
    (*pred)[size_t(i)] = saved - h;
    const double minus = loss();
    (*pred)[size_t(i)] = saved;
    return (plus - minus) / (double(saved + h) - double(saved - h));
}

}  // namespace

int main() {
    // MSE by hand: d = {0.5, 0, -2}, mean d^2 = 4.25 / 3, grad = 2 d / 3
    {
        const float pred[3] = {1.0f, 2.0f, -1.0f}, target[3] = {0.5f, 2.0f, 1.0f};
        float grad[3];
        CHECK_NEAR(mse_loss(pred, target, 3, grad), 4.25 / 3.0, 1e-7);
        CHECK_NEAR(grad[0], 1.0 / 3.0, 1e-7);
        CHECK(grad[1] == 0.0f);
        CHECK_NEAR(grad[2], -4.0 / 3.0, 1e-7);
        CHECK_NEAR(mse_loss(pred, target, 3, nullptr), 4.25 / 3.0, 1e-7);
    }
    // Huber, delta 1, by hand: d = {0.5, 0, -2, 1, 3, -0.25}
    //   h = {0.125, 0, 1.5, 0.5, 2.5, 0.03125}, mean = 4.65625 / 6
    //   grad = {0.5, 0, -1, 1, 1, -0.25} / 6   (at |d| = delta the two sides agree: +-delta)
    {
        const float pred[6] = {0.5f, 1.0f, -2.0f, 2.0f, 3.0f, -0.25f};
        const float target[6] = {0.0f, 1.0f, 0.0f, 1.0f, 0.0f, 0.0f};
        float grad[6];
        CHECK_NEAR(huber_loss(pred, target, 6, 1.0f, grad), 4.65625 / 6.0, 1e-7);
        const double want[6] = {0.5, 0.0, -1.0, 1.0, 1.0, -0.25};
        for (int i = 0; i < 6; ++i) CHECK_NEAR(grad[i], want[i] / 6.0, 1e-8);
    }
    // Huber, delta 0.5: d = {0.25, -1}: h = {0.03125, 0.5 (1 - 0.25)} = {0.03125, 0.375}
    {
        const float pred[2] = {0.25f, -1.0f}, target[2] = {0.0f, 0.0f};
        float grad[2];
        CHECK_NEAR(huber_loss(pred, target, 2, 0.5f, grad), (0.03125 + 0.375) / 2.0, 1e-8);
        CHECK_NEAR(grad[0], 0.25 / 2.0, 1e-8);
        CHECK_NEAR(grad[1], -0.5 / 2.0, 1e-8);
    }
    // central differences on both sides of the kink, and far from it, for both losses
    {
        const std::vector<float> d = {0.99f, 1.01f, -0.99f, -1.01f, 0.3f, -2.5f, 4.0f, 0.0f};
        const int n = int(d.size());
        Rng rng(3);
        std::vector<float> target(d.size()), pred(d.size()), grad(d.size());
        for (int i = 0; i < n; ++i) {
            target[size_t(i)] = rng.uniform(-1.0f, 1.0f);
            pred[size_t(i)] = target[size_t(i)] + d[size_t(i)];
        }
        const float h = 1.0f / 256.0f;   // smaller than every distance to the kink
        huber_loss(pred.data(), target.data(), n, 1.0f, grad.data());
        for (int i = 0; i < n; ++i) {
            const double fd = loss_slope(&pred, i, h, [&]() {
                return double(huber_loss(pred.data(), target.data(), n, 1.0f, nullptr));
            });
            CHECK_NEAR(grad[size_t(i)], fd, 2e-5);
        }
        mse_loss(pred.data(), target.data(), n, grad.data());
        for (int i = 0; i < n; ++i) {
            const double fd = loss_slope(&pred, i, h, [&]() {
                return double(mse_loss(pred.data(), target.data(), n, nullptr));
            });
            CHECK_NEAR(grad[size_t(i)], fd, 2e-5);
        }
    }
    std::printf("nn loss ok\n");
    return 0;
}
