#include "diffusion/ddpm_sampler.h"

#include <cassert>
#include <cstring>

namespace {

// the clamp to [-1, 1]; NaN stays NaN
float clamp_unit(float v) { return v < -1.0f ? -1.0f : (v > 1.0f ? 1.0f : v); }

// the clamp's local gradient: 1 inside [-1, 1] (bounds included), 0 where it clipped (or NaN)
float unit_mask(float v) { return v >= -1.0f && v <= 1.0f ? 1.0f : 0.0f; }

}  // namespace

DdpmSampler::DdpmSampler(const Denoiser& net, const VpSchedule& schedule, int max_batch,
                         SamplerMode mode)
    : net_(net), schedule_(schedule), max_batch_(max_batch), mode_(mode) {
    assert(schedule.steps == net.config().steps);
    assert(max_batch >= 1);
    const size_t row = size_t(max_batch) * size_t(net.x_dim());   // one (max_batch x x_dim) block
    const size_t steps = size_t(schedule.steps);
    noise_.resize(steps * row);
    x_a_.resize(row);
    x_b_.resize(row);
    if (mode != SamplerMode::differentiable) {
        const bool packed = mode == SamplerMode::acting_packed;
        acting_ = ActingDenoiser(net, max_batch, packed ? DenoiserWeights::packed : DenoiserWeights::in_place);
    } else {
        tapes_.assign(steps, DenoiserTape(net, max_batch));
        steps_.resize(size_t(max_batch));
        x0_masks_.resize(steps * row);
        final_mask_.resize(row);
        grad_x_.resize(row);
        d_eps_.resize(row);
        dx_net_.resize(row);
    }
}

void DdpmSampler::draw_noise(int B, Rng* rng) {
    const int n = noise_size(B);
    for (int k = 0; k < n; ++k) noise_[size_t(k)] = rng->normal();
}

void DdpmSampler::sample(const float* params, const float* cond, int B, Rng* rng, float* x) {
    assert(B >= 1 && B <= max_batch_);
    draw_noise(B, rng);
    sample_with_noise(params, cond, B, noise_.data(), x);
}

void DdpmSampler::sample_with_noise(const float* params, const float* cond, int B,
                                    const float* noise, float* x) {
    if (mode_ != SamplerMode::differentiable) acting_.set_params(params);
    run(params, cond, B, noise, x);
}

void DdpmSampler::prepare(const float* params) {
    assert(mode_ == SamplerMode::acting_packed);
    acting_.set_params(params);
}

void DdpmSampler::sample_prepared(const float* cond, int B, Rng* rng, float* x) {
    assert(mode_ == SamplerMode::acting_packed && B >= 1 && B <= max_batch_);
    draw_noise(B, rng);
    run(nullptr, cond, B, noise_.data(), x);
}

void DdpmSampler::run(const float* params, const float* cond, int B, const float* noise, float* x) {
    assert(B >= 1 && B <= max_batch_);
    const int N = schedule_.steps;
    const int n = B * net_.x_dim();   // entries of one (B x x_dim) block
    const bool differentiable = mode_ == SamplerMode::differentiable;
    batch_ = B;
    float* cur = x_a_.data();
    float* next = x_b_.data();
    std::memcpy(cur, noise, size_t(n) * sizeof(float));   // x_N
    for (int k = 0; k < N; ++k) {
        const int i = N - 1 - k;
        // the noise prediction of this step: on its own tape when differentiable
        const float* eps;
        if (differentiable) {
            for (int r = 0; r < B; ++r) steps_[size_t(r)] = i;
            eps = net_.forward(params, cur, steps_.data(), cond, B, &tapes_[size_t(k)]);
        } else {
            eps = acting_.forward(cur, i, cond, B);
        }
        // predicted x0, clamped, then the posterior mean plus noise
        const float a = schedule_.sqrt_recip_alpha_bar[size_t(i)];
        const float b = schedule_.sqrt_recipm1_alpha_bar[size_t(i)];
        const float c1 = schedule_.posterior_c1[size_t(i)];
        const float c2 = schedule_.posterior_c2[size_t(i)];
        float* mask = differentiable ? x0_masks_.data() + size_t(k) * n : nullptr;
        for (int e = 0; e < n; ++e) {
            const float x0 = a * cur[e] - b * eps[e];
            next[e] = c1 * clamp_unit(x0) + c2 * cur[e];
            if (mask) mask[e] = unit_mask(x0);
        }
        if (i > 0) {
            const float s = schedule_.posterior_std[size_t(i)];
            const float* z = noise + size_t(N - i) * n;
            for (int e = 0; e < n; ++e) next[e] += s * z[e];
        }
        float* swap = cur;
        cur = next;
        next = swap;
    }
    // the final clamp
    for (int e = 0; e < n; ++e) x[e] = clamp_unit(cur[e]);
    if (differentiable)
        for (int e = 0; e < n; ++e) final_mask_[size_t(e)] = unit_mask(cur[e]);
}

void DdpmSampler::backward(const float* params, float* grads, const float* dx) {
    assert(mode_ == SamplerMode::differentiable && batch_ >= 1);
    const int N = schedule_.steps;
    const int n = batch_ * net_.x_dim();
    float* g = grad_x_.data();   // d loss / d (the output of the step being undone)
    float* d_eps = d_eps_.data();
    float* dx_net = dx_net_.data();
    for (int e = 0; e < n; ++e) g[e] = dx[e] * final_mask_[size_t(e)];
    // the steps in reverse order of the calls: step i was call k = N-1-i
    for (int i = 0; i < N; ++i) {
        const int k = N - 1 - i;
        const float a = schedule_.sqrt_recip_alpha_bar[size_t(i)];
        const float b = schedule_.sqrt_recipm1_alpha_bar[size_t(i)];
        const float c1 = schedule_.posterior_c1[size_t(i)];
        const float c2 = schedule_.posterior_c2[size_t(i)];
        const float* mask = x0_masks_.data() + size_t(k) * n;
        // through the posterior mean and the x0 clamp: to eps_theta, and to x directly
        for (int e = 0; e < n; ++e) {
            const float d_x0 = c1 * g[e] * mask[e];
            d_eps[e] = -b * d_x0;
            g[e] = c2 * g[e] + a * d_x0;
        }
        // through the denoiser: its parameters, and its input x unless that is x_N (a constant)
        const bool first_call = k == 0;
        net_.backward(params, grads, &tapes_[size_t(k)], d_eps, first_call ? nullptr : dx_net);
        if (!first_call)
            for (int e = 0; e < n; ++e) g[e] += dx_net[e];
    }
}
