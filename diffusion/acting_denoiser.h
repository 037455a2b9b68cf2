// ActingDenoiser: the Denoiser's forward for acting (no gradients, no tapes kept), with every
// row at one step index, as the reverse chain calls it. The time embedding depends on the step
// index alone, so set_params() runs the time MLP once on every step's sinusoid and keeps the
// table; forward() then runs only the trunk, whose weights are either
//   in place: read from the params given to set_params, by Mlp::forward (a batch of rows: the
//     products of the training path, without repacking anything), or
//   packed: copied once by set_params, transposed, into a PackedMlp (diffusion/packed_mlp.h),
//     whose batch-1 forward streams each weight once (decisions on fixed parameters).
// Either way forward() gives the bits of Denoiser::forward on the same parameters, and
// allocates nothing.
//
//   ActingDenoiser act(net, 1, DenoiserWeights::packed);
//   act.set_params(params.values());                       // after every change of the parameters
//   const float* eps = act.forward(x, i, cond, 1);         // (1 x x_dim) at step index i
#pragma once
#include <vector>

#include "diffusion/denoiser.h"
#include "diffusion/packed_mlp.h"
#include "nn/mlp.h"

enum class DenoiserWeights {
    in_place,   // the trunk reads the params of set_params, which must stay alive and unchanged
                // until the last forward
    packed,     // set_params copies the trunk's weights, transposed
};

class ActingDenoiser {
public:
    ActingDenoiser() = default;
    // buffers for up to max_batch rows (>= 1)
    ActingDenoiser(const Denoiser& net, int max_batch, DenoiserWeights weights);

    int max_batch() const { return max_batch_; }
    DenoiserWeights weights() const { return weights_; }

    // takes params (the store's values): tabulates the time embedding of every step index, and
    // packs the trunk's weights (packed) or keeps the pointer (in place)
    void set_params(const float* params);
    // eps (B x x_dim) for x (B x x_dim), every row at step index step in [0, config.steps),
    // cond (B x cond_dim), 1 <= B <= max_batch, at the params of the last set_params; returns
    // an internal buffer valid until the next forward
    const float* forward(const float* x, int step, const float* cond, int B);

private:
    Denoiser net_;
    DenoiserWeights weights_ = DenoiserWeights::in_place;
    int max_batch_ = 0;
    const float* params_ = nullptr;   // in place: the params of set_params
    MlpTape time_tape_;               // (steps rows) the time MLP on every step's sinusoid
    MlpTape trunk_tape_;              // in place: (max_batch rows)
    PackedMlp packed_trunk_;          // packed
    std::vector<float> sinusoids_;    // (steps x t_dim) the time MLP's inputs
    std::vector<float> t_emb_;        // (steps x t_dim) its outputs at the params
    std::vector<float> input_;        // (max_batch x trunk_in) rows [x, t_emb, cond]
};
