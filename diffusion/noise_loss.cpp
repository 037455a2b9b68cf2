#include "diffusion/noise_loss.h"

#include <cassert>

#include "nn/loss.h"

NoisePredictionLoss::NoisePredictionLoss(const Denoiser& net, const VpSchedule& schedule,
                                         int max_batch)
    : net_(net),
      schedule_(schedule),
      max_batch_(max_batch),
      tape_(net, max_batch),
      steps_(size_t(max_batch)),
      eps_(size_t(max_batch) * size_t(net.x_dim())),
      x_noisy_(size_t(max_batch) * size_t(net.x_dim())),
      d_pred_(size_t(max_batch) * size_t(net.x_dim())) {
    assert(schedule.steps == net.config().steps);
}

float NoisePredictionLoss::loss_and_backward(const float* params, float* grads, const float* x0,
                                             const float* cond, int B, Rng* rng) {
    assert(B >= 1 && B <= max_batch_);
    for (int r = 0; r < B; ++r) steps_[size_t(r)] = int(rng->below(uint64_t(schedule_.steps)));
    const int n = B * net_.x_dim();
    for (int k = 0; k < n; ++k) eps_[size_t(k)] = rng->normal();
    return loss_with_noise(params, grads, x0, cond, steps_.data(), eps_.data(), B);
}

float NoisePredictionLoss::loss_with_noise(const float* params, float* grads, const float* x0,
                                           const float* cond, const int* steps, const float* eps,
                                           int B) {
    assert(B >= 1 && B <= max_batch_);
    const int G = net_.x_dim();
    // forward diffusion of each row to its step
    for (int r = 0; r < B; ++r) {
        const int i = steps[r];
        assert(i >= 0 && i < schedule_.steps);
        const float a = schedule_.sqrt_alpha_bar[size_t(i)];
        const float s = schedule_.sqrt_one_minus_alpha_bar[size_t(i)];
        for (int j = 0; j < G; ++j) {
            const size_t k = size_t(r) * G + j;
            x_noisy_[k] = a * x0[k] + s * eps[k];
        }
    }
    // predict the noise, mean squared error, backward into the parameters
    const float* pred = net_.forward(params, x_noisy_.data(), steps, cond, B, &tape_);
    const float loss = mse_loss(pred, eps, B * G, grads ? d_pred_.data() : nullptr);
    if (grads) net_.backward(params, grads, &tape_, d_pred_.data(), nullptr);
    return loss;
}
