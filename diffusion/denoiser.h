// Denoiser: the noise predictor eps_theta(x_i, i, cond) of the DDPM high level (spec algorithm.md
// §2), with hand-written forward and backward passes built from nn/ Mlps.
//
//   time embedding: 16-d sinusoid of the integer step i -> Linear 16->32 -> Mish -> Linear 32->16
//   trunk: [x_i, t_emb, cond] -> 3 x (Linear hidden, Mish) -> Linear x_dim
// where cond = [state, final goal]. The time MLP's parameters come first in the store, then the
// trunk's (torch's parameter order for a module holding time, then trunk).
//
// Like an Mlp, the object only describes the layers and where their parameters sit in a
// ParamStore, so it runs on any copy of that store (the EMA copy). Each forward call records
// its activations on a caller-owned DenoiserTape; calls that are all backpropagated (the steps of
// a sampled chain) each use their own tape. Acting without tapes: diffusion/acting_denoiser.h.
//
//   ParamStore params;
//   Denoiser net(DenoiserConfig{2, 32}, &params);      // subgoal dim 2, condition dim 32
//   Rng rng(1);
//   net.init_default(params.values(), &rng);
//   DenoiserTape tape(net, 128);
//   const float* eps = net.forward(params.values(), x, steps, cond, 128, &tape);  // (128 x 2)
//   net.backward(params.values(), params.grads(), &tape, d_eps, dx);
#pragma once
#include <string>
#include <vector>

#include "core/rng.h"
#include "nn/mlp.h"
#include "nn/params.h"

struct DenoiserConfig {
    int x_dim = 2;       // G: the (normalised) subgoal dimension
    int cond_dim = 32;   // state + final goal
    int hidden = 256;    // width of the trunk's three hidden layers
    int t_dim = 16;      // sinusoid width (even, >= 4); the time MLP is t_dim -> 2 t_dim -> t_dim
    int steps = 5;       // N: step indices 0..N-1 are embedded (their sinusoids are tabulated once)
};

// true when every size is valid; false with *error naming the bad field otherwise
bool denoiser_config_valid(const DenoiserConfig& config, std::string* error);

class DenoiserTape;

class Denoiser {
public:
    Denoiser() = default;
    // config must be valid (asserted; see denoiser_config_valid). Reserves the parameters in
    // store, time MLP then trunk, in one contiguous range.
    Denoiser(const DenoiserConfig& config, ParamStore* store);

    const DenoiserConfig& config() const { return config_; }
    int x_dim() const { return config_.x_dim; }
    int cond_dim() const { return config_.cond_dim; }
    int trunk_in_dim() const { return trunk_.in_dim(); }   // x_dim + t_dim + cond_dim
    const Mlp& time_mlp() const { return time_; }
    const Mlp& trunk() const { return trunk_; }
    // (t_dim) the time MLP's input for step index step in [0, config.steps)
    const float* sinusoid(int step) const { return sinusoids_.data() + size_t(step) * size_t(config_.t_dim); }
    // the range of the store holding this network's parameters
    int param_offset() const { return time_.param_offset(); }
    int param_count() const { return time_.param_count() + trunk_.param_count(); }

    // PyTorch default Linear init of every layer, time MLP then trunk; params is the store's values
    void init_default(float* params, Rng* rng) const;

    // eps (B x x_dim) for x (B x x_dim), steps (B) in [0, config.steps), cond (B x cond_dim);
    // B <= tape->max_batch(). Returns the tape's output.
    const float* forward(const float* params, const float* x, const int* steps, const float* cond,
                         int B, DenoiserTape* tape) const;

    // backward of the forward recorded in tape, from d_eps (B x x_dim):
    //   grads (the store's gradients): parameter gradients of the trunk and, through t_emb, of
    //   the time MLP added (+=), skipped when null
    //   dx (B x x_dim): gradient w.r.t. x written, skipped when null
    void backward(const float* params, float* grads, DenoiserTape* tape, const float* d_eps,
                  float* dx) const;

private:
    DenoiserConfig config_;
    Mlp time_;
    Mlp trunk_;
    std::vector<float> sinusoids_;   // (steps x t_dim) the embedding of each step index
};

// The activations of one Denoiser forward call and the scratch of its backward, sized once for
// max_batch rows.
class DenoiserTape {
public:
    DenoiserTape() = default;
    DenoiserTape(const Denoiser& net, int max_batch);

    int max_batch() const { return max_batch_; }
    int batch() const { return trunk_.batch(); }
    const float* output() const { return trunk_.output(); }   // (batch x x_dim)

private:
    friend class Denoiser;
    int max_batch_ = 0;
    MlpTape time_;                     // the time MLP's activations
    MlpTape trunk_;                    // the trunk's activations
    std::vector<float> sinusoid_;      // (max_batch x t_dim) the time MLP's input
    std::vector<float> trunk_input_;   // (max_batch x trunk_in) [x, t_emb, cond]
    std::vector<float> d_trunk_input_; // (max_batch x trunk_in) backward scratch
    std::vector<float> d_t_emb_;       // (max_batch x t_dim) backward scratch
};
