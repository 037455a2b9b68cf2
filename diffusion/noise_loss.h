// NoisePredictionLoss: the DDPM training loss L_dm of spec algorithm.md §2 and its backward,
//   L_dm = mean over batch and dims of (eps - eps_theta(sqrt(abar_i) x0 + sqrt(1 - abar_i) eps, i, cond))^2
// with i uniform in [0, N) and eps ~ N(0, I) per row (torch's F.mse_loss on (B x G)).
//
// The object holds copies of the network description and the schedule, and every buffer, sized
// once for max_batch rows: a call allocates nothing. It runs on any copy of the store.
//
//   NoisePredictionLoss dm(net, VpSchedule(5), 128);
//   params.zero_grad();
//   const float l_dm = dm.loss_and_backward(params.values(), params.grads(), x0, cond, 128, &rng);
#pragma once
#include <vector>

#include "core/rng.h"
#include "diffusion/denoiser.h"
#include "diffusion/vp_schedule.h"

class NoisePredictionLoss {
public:
    NoisePredictionLoss() = default;
    // schedule.steps must equal net.config().steps (asserted)
    NoisePredictionLoss(const Denoiser& net, const VpSchedule& schedule, int max_batch);

    int max_batch() const { return max_batch_; }

    // draws the steps (B, rng.below(N) row by row) then eps (B x x_dim, rng.normal() row-major)
    // and returns loss_with_noise of them
    float loss_and_backward(const float* params, float* grads, const float* x0, const float* cond,
                            int B, Rng* rng);

    // L_dm for x0 (B x x_dim) (the normalised subgoals), cond (B x cond_dim), steps (B) and
    // eps (B x x_dim) given; B <= max_batch. Adds its parameter gradients (+=) into grads unless
    // grads is null.
    float loss_with_noise(const float* params, float* grads, const float* x0, const float* cond,
                          const int* steps, const float* eps, int B);

private:
    Denoiser net_;
    VpSchedule schedule_;
    int max_batch_ = 0;
    DenoiserTape tape_;
    std::vector<int> steps_;       // (max_batch) draws of loss_and_backward
    std::vector<float> eps_;       // (max_batch x x_dim) draws of loss_and_backward
    std::vector<float> x_noisy_;   // (max_batch x x_dim) the denoiser's input
    std::vector<float> d_pred_;    // (max_batch x x_dim) d L_dm / d eps_theta
};
