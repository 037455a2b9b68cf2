#include "diffusion/denoiser.h"

#include <cassert>
#include <cstring>

#include "nn/embedding.h"

bool denoiser_config_valid(const DenoiserConfig& c, std::string* error) {
    const char* bad = nullptr;
    if (c.x_dim < 1) bad = "x_dim must be >= 1";
    else if (c.cond_dim < 0) bad = "cond_dim must be >= 0";
    else if (c.hidden < 1) bad = "hidden must be >= 1";
    else if (c.t_dim < 4 || c.t_dim % 2 != 0) bad = "t_dim must be even and >= 4";
    else if (c.steps < 1) bad = "steps must be >= 1";
    if (!bad) return true;
    *error = std::string("denoiser config: ") + bad;
    return false;
}

Denoiser::Denoiser(const DenoiserConfig& config, ParamStore* store) : config_(config) {
    std::string error;
    assert(denoiser_config_valid(config, &error));
    (void)error;
    const int t = config.t_dim, h = config.hidden;
    time_ = Mlp({t, 2 * t, t}, Activation::mish, Activation::none, store);
    trunk_ = Mlp({config.x_dim + t + config.cond_dim, h, h, h, config.x_dim}, Activation::mish,
                 Activation::none, store);
    // the sinusoid of every step index, once
    std::vector<float> indices(size_t(config.steps));
    for (int i = 0; i < config.steps; ++i) indices[size_t(i)] = float(i);
    sinusoids_.resize(size_t(config.steps) * size_t(t));
    sinusoidal_embedding(indices.data(), config.steps, t, sinusoids_.data());
}

void Denoiser::init_default(float* params, Rng* rng) const {
    time_.init_default(params, rng);
    trunk_.init_default(params, rng);
}

const float* Denoiser::forward(const float* params, const float* x, const int* steps,
                               const float* cond, int B, DenoiserTape* tape) const {
    assert(B >= 0 && B <= tape->max_batch_);
    const int G = config_.x_dim, T = config_.t_dim, C = config_.cond_dim;
    const int in = trunk_in_dim();
    // time MLP on the tabulated sinusoids of the step indices
    float* sinusoid = tape->sinusoid_.data();
    for (int r = 0; r < B; ++r) {
        assert(steps[r] >= 0 && steps[r] < config_.steps);
        std::memcpy(sinusoid + size_t(r) * T, sinusoids_.data() + size_t(steps[r]) * T,
                    size_t(T) * sizeof(float));
    }
    const float* t_emb = time_.forward(params, sinusoid, B, &tape->time_);   // (B x T)
    // trunk input rows [x, t_emb, cond]
    float* input = tape->trunk_input_.data();
    for (int r = 0; r < B; ++r) {
        float* row = input + size_t(r) * in;
        std::memcpy(row, x + size_t(r) * G, size_t(G) * sizeof(float));
        std::memcpy(row + G, t_emb + size_t(r) * T, size_t(T) * sizeof(float));
        std::memcpy(row + G + T, cond + size_t(r) * C, size_t(C) * sizeof(float));
    }
    return trunk_.forward(params, input, B, &tape->trunk_);
}

void Denoiser::backward(const float* params, float* grads, DenoiserTape* tape, const float* d_eps,
                        float* dx) const {
    if (!grads && !dx) return;
    const int B = tape->batch();
    const int G = config_.x_dim, T = config_.t_dim;
    const int in = trunk_in_dim();
    // trunk, down to the gradient of its whole input row
    float* d_input = tape->d_trunk_input_.data();
    trunk_.backward(params, grads, &tape->trunk_, d_eps, d_input);
    // the x part of each row
    if (dx)
        for (int r = 0; r < B; ++r)
            std::memcpy(dx + size_t(r) * G, d_input + size_t(r) * in, size_t(G) * sizeof(float));
    if (!grads) return;
    // the t_emb part into the time MLP's parameters
    float* d_t_emb = tape->d_t_emb_.data();
    for (int r = 0; r < B; ++r)
        std::memcpy(d_t_emb + size_t(r) * T, d_input + size_t(r) * in + G, size_t(T) * sizeof(float));
    time_.backward(params, grads, &tape->time_, d_t_emb, nullptr);
}

DenoiserTape::DenoiserTape(const Denoiser& net, int max_batch)
    : max_batch_(max_batch),
      time_(net.time_mlp(), max_batch),
      trunk_(net.trunk(), max_batch),
      sinusoid_(size_t(max_batch) * size_t(net.config().t_dim)),
      trunk_input_(size_t(max_batch) * size_t(net.trunk_in_dim())),
      d_trunk_input_(size_t(max_batch) * size_t(net.trunk_in_dim())),
      d_t_emb_(size_t(max_batch) * size_t(net.config().t_dim)) {}
