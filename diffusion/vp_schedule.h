// The variance-preserving noise schedule of the DDPM high level (spec algorithm.md §2), for any
// number of steps N, and the per-step constants that training and sampling read.
//
// For t = 1..N (stored at the 0-based index i = t - 1):
//   alpha_t = exp(-0.1/N - 0.5 (10 - 0.1) (2t - 1) / N^2),  beta = 1 - alpha,
//   alpha_bar = prod_{s <= t} alpha_s,  alpha_bar_prev = alpha_bar of the step before (1 at i = 0),
//   posterior variance = beta (1 - alpha_bar_prev) / (1 - alpha_bar),
//   c1 = beta sqrt(alpha_bar_prev) / (1 - alpha_bar)   (posterior mean coefficient of x0),
//   c2 = (1 - alpha_bar_prev) sqrt(alpha) / (1 - alpha_bar)   (of x_t).
// Everything is computed in double and rounded to float once.
//
//   const VpSchedule s(5);
//   x_noisy = s.sqrt_alpha_bar[i] * x0 + s.sqrt_one_minus_alpha_bar[i] * eps;
#pragma once
#include <vector>

struct VpSchedule {
    VpSchedule() = default;
    // steps >= 1 (asserted)
    explicit VpSchedule(int steps);

    int steps = 0;
    // each (steps), indexed by i = 0..steps-1
    std::vector<float> alpha;
    std::vector<float> beta;
    std::vector<float> alpha_bar;
    std::vector<float> alpha_bar_prev;
    std::vector<float> posterior_variance;
    std::vector<float> posterior_std;             // sqrt(posterior variance); 0 at i = 0
    std::vector<float> posterior_c1;              // coefficient of x0 in the posterior mean
    std::vector<float> posterior_c2;              // coefficient of x_t in the posterior mean
    std::vector<float> sqrt_recip_alpha_bar;      // sqrt(1 / alpha_bar)
    std::vector<float> sqrt_recipm1_alpha_bar;    // sqrt(1 / alpha_bar - 1)
    std::vector<float> sqrt_alpha_bar;
    std::vector<float> sqrt_one_minus_alpha_bar;
};
