// Double-precision references for the diffusion tests, written from the formulas of spec
// algorithm.md §2 independently of diffusion/*.cpp: the denoiser (the sinusoid computed here,
// the two MLPs by ref_mlp_forward of tests/nn_reference.h, reading only the layer layout), the
// reverse chain with its clamps, and L_dm. The chain and the loss read the schedule's stored
// constants (as doubles), so a test may alter them; tests/test_diffusion_schedule.cpp checks
// the constants themselves.
#pragma once
#include <cmath>
#include <vector>

#include "diffusion/denoiser.h"
#include "diffusion/vp_schedule.h"
#include "tests/nn_reference.h"

// [sin(step f_j) | cos(step f_j)], f_j = 10000^(-j / (dim/2 - 1)), j < dim/2
inline std::vector<double> ref_sinusoid(int step, int dim) {
    const int half = dim / 2;
    std::vector<double> out(static_cast<size_t>(dim));
    for (int j = 0; j < half; ++j) {
        const double f = std::pow(10000.0, -double(j) / double(half - 1));
        out[size_t(j)] = std::sin(step * f);
        out[size_t(half + j)] = std::cos(step * f);
    }
    return out;
}

// eps (B x x_dim) for x (B x x_dim), steps (B), cond (B x cond_dim); params in the store layout
inline std::vector<double> ref_denoiser(const Denoiser& net, const std::vector<double>& params,
                                        const std::vector<double>& x, const int* steps,
                                        const std::vector<double>& cond, int B) {
    const int G = net.x_dim(), C = net.cond_dim(), T = net.config().t_dim;
    std::vector<double> sinusoids;
    for (int r = 0; r < B; ++r) {
        const std::vector<double> s = ref_sinusoid(steps[r], T);
        sinusoids.insert(sinusoids.end(), s.begin(), s.end());
    }
    const std::vector<double> t_emb = ref_mlp_forward(net.time_mlp(), params, sinusoids, B);
    std::vector<double> input;
    for (int r = 0; r < B; ++r) {
        input.insert(input.end(), x.begin() + r * G, x.begin() + (r + 1) * G);
        input.insert(input.end(), t_emb.begin() + r * T, t_emb.begin() + (r + 1) * T);
        input.insert(input.end(), cond.begin() + r * C, cond.begin() + (r + 1) * C);
    }
    return ref_mlp_forward(net.trunk(), params, input, B);
}

// what the clamps of one reference chain did
struct RefChainStats {
    int x0_clipped = 0;      // clamp inputs of the predicted x0 outside [-1, 1]
    int x0_total = 0;
    int final_clipped = 0;   // of the final clamp
    int final_total = 0;
    // min over the clamp inputs v of ||v| - 1|, the distance to a kink; inputs exactly +-1 are
    // left out: the final clamp receives them from a clipped x0 when c1 = 1 and c2 = 0 (the last
    // step), and they stay exactly +-1 under small changes of the parameters
    double margin = 1e9;
};

inline double ref_clamp(double v, RefChainStats* st, bool final_clamp) {
    const bool clipped = std::fabs(v) > 1.0;
    (final_clamp ? st->final_clipped : st->x0_clipped) += clipped;
    (final_clamp ? st->final_total : st->x0_total) += 1;
    const double m = std::fabs(std::fabs(v) - 1.0);
    if (m > 0.0 && m < st->margin) st->margin = m;
    return v > 1.0 ? 1.0 : (v < -1.0 ? -1.0 : v);
}

// the sample (B x x_dim) of the reverse chain from noise (steps x B x x_dim: x_N, then z of
// i = N-1 .. 1), cond (B x cond_dim)
inline std::vector<double> ref_chain(const Denoiser& net, const VpSchedule& s,
                                     const std::vector<double>& params,
                                     const std::vector<double>& cond,
                                     const std::vector<double>& noise, int B,
                                     RefChainStats* stats) {
    const int N = s.steps, n = B * net.x_dim();
    RefChainStats local;
    RefChainStats* st = stats ? stats : &local;
    std::vector<double> x(noise.begin(), noise.begin() + n);
    std::vector<int> steps(static_cast<size_t>(B));
    for (int i = N - 1; i >= 0; --i) {
        for (int& v : steps) v = i;
        const std::vector<double> eps = ref_denoiser(net, params, x, steps.data(), cond, B);
        for (int e = 0; e < n; ++e) {
            const double x0 = ref_clamp(double(s.sqrt_recip_alpha_bar[i]) * x[e] -
                                            double(s.sqrt_recipm1_alpha_bar[i]) * eps[e],
                                        st, false);
            double next = double(s.posterior_c1[i]) * x0 + double(s.posterior_c2[i]) * x[e];
            if (i > 0) next += double(s.posterior_std[i]) * noise[size_t((N - i) * n + e)];
            x[e] = next;
        }
    }
    for (double& v : x) v = ref_clamp(v, st, true);
    return x;
}

// L_dm: mean over the (B x x_dim) entries of (eps - eps_theta(sqrt(abar) x0 + sqrt(1-abar) eps))^2
inline double ref_noise_loss(const Denoiser& net, const VpSchedule& s,
                             const std::vector<double>& params, const std::vector<double>& x0,
                             const std::vector<double>& cond, const int* steps,
                             const std::vector<double>& eps, int B) {
    const int G = net.x_dim();
    std::vector<double> noisy(x0.size());
    for (int r = 0; r < B; ++r)
        for (int j = 0; j < G; ++j) {
            const size_t k = size_t(r * G + j);
            noisy[k] = double(s.sqrt_alpha_bar[steps[r]]) * x0[k] +
                       double(s.sqrt_one_minus_alpha_bar[steps[r]]) * eps[k];
        }
    const std::vector<double> pred = ref_denoiser(net, params, noisy, steps, cond, B);
    double sum = 0.0;
    for (size_t k = 0; k < pred.size(); ++k) sum += (eps[k] - pred[k]) * (eps[k] - pred[k]);
    return sum / double(pred.size());
}
