#include "diffusion/acting_denoiser.h"

#include <cassert>
#include <cstring>

ActingDenoiser::ActingDenoiser(const Denoiser& net, int max_batch, DenoiserWeights weights)
    : net_(net), weights_(weights), max_batch_(max_batch), time_tape_(net.time_mlp(), net.config().steps) {
    assert(max_batch >= 1);
    if (weights == DenoiserWeights::packed)
        packed_trunk_ = PackedMlp(net.trunk(), max_batch);
    else
        trunk_tape_ = MlpTape(net.trunk(), max_batch);
    const size_t table = size_t(net.config().steps) * size_t(net.config().t_dim);
    sinusoids_.assign(net.sinusoid(0), net.sinusoid(0) + table);
    t_emb_.assign(table, 0.0f);
    input_.assign(size_t(max_batch) * size_t(net.trunk_in_dim()), 0.0f);
}

void ActingDenoiser::set_params(const float* params) {
    const float* t_emb = net_.time_mlp().infer(params, sinusoids_.data(), net_.config().steps, &time_tape_);
    std::memcpy(t_emb_.data(), t_emb, t_emb_.size() * sizeof(float));
    if (weights_ == DenoiserWeights::packed)
        packed_trunk_.pack(params);
    else
        params_ = params;
}

const float* ActingDenoiser::forward(const float* x, int step, const float* cond, int B) {
    assert(B >= 1 && B <= max_batch_);
    assert(step >= 0 && step < net_.config().steps);
    const int G = net_.x_dim(), T = net_.config().t_dim, C = net_.cond_dim(), in = G + T + C;
    const float* t_emb = t_emb_.data() + size_t(step) * T;
    for (int r = 0; r < B; ++r) {
        float* row = input_.data() + size_t(r) * in;
        std::memcpy(row, x + size_t(r) * G, size_t(G) * sizeof(float));
        std::memcpy(row + G, t_emb, size_t(T) * sizeof(float));
        std::memcpy(row + G + T, cond + size_t(r) * C, size_t(C) * sizeof(float));
    }
    if (weights_ == DenoiserWeights::packed) return packed_trunk_.forward(input_.data(), B);
    assert(params_);
    return net_.trunk().infer(params_, input_.data(), B, &trunk_tape_);
}
