// DdpmSampler: the reverse chain of the DDPM high level (spec algorithm.md §2), for acting
// (no gradients) or differentiable (every step recorded, so that a loss on the sample, L_dpg
// and L_gp, backpropagates through all N denoiser calls into the parameters).
//
// With x_N ~ N(0, I), for i = N-1 .. 0:
//   x0 = clamp(sqrt(1/abar_i) x - sqrt(1/abar_i - 1) eps_theta(x, i, cond), -1, 1)
//   x  = c1_i x0 + c2_i x + [i > 0] posterior_std_i z_i,   z_i ~ N(0, I)
// and the sample is clamp(x, -1, 1). The injected noises are constants of the backward pass; a
// clamp passes the gradient where its input lies in [-1, 1] (bounds included, as torch's clamp)
// and zero where it clipped.
//
// The noises of one call, (steps x B x x_dim), in the order they are drawn: block 0 is x_N,
// block k = 1..N-1 is z of step i = N - k (no noise at i = 0). sample() draws them row-major
// with rng.normal(); sample_with_noise() takes them from the caller (tests).
//
// Every buffer is sized once for max_batch rows (differentiable mode: one DenoiserTape per
// step); sample and backward allocate nothing. The object holds copies of the network
// description and the schedule and runs on any copy of the store (the EMA copy).
//
// The acting modes run the denoiser without tapes (diffusion/acting_denoiser.h: the time
// embedding of every step tabulated once per call), with the bits of the differentiable
// mode's forward. acting reads the trunk's weights in place from the params of each call, by
// the batched products of the training path (the target subgoals, whose parameters change
// every update). acting_packed runs on a copy packed by prepare(), the weights transposed so
// that a batch-1 chain streams each weight once per step, for a caller whose parameters stay
// fixed over many calls (decisions between updates, a loaded policy):
//
//   DdpmSampler act(net, VpSchedule(5), 128, SamplerMode::acting);
//   act.sample(params.values(), cond, 128, &rng, x);               // x (128 x G) in [-1, 1]
//   DdpmSampler decide(net, VpSchedule(5), 1, SamplerMode::acting_packed);
//   decide.prepare(params.values());                               // after each change of params
//   decide.sample_prepared(cond, 1, &rng, x);                      // x (1 x G), as sample() gives
//
//   DdpmSampler chain(net, VpSchedule(5), 128, SamplerMode::differentiable);
//   chain.sample(params.values(), cond, 128, &rng, g0);            // g0 (128 x G)
//   ... dL/dg0 from the critic and the GP prior ...
//   chain.backward(params.values(), params.grads(), d_g0);         // grads += dL/dtheta
#pragma once
#include <vector>

#include "core/rng.h"
#include "diffusion/acting_denoiser.h"
#include "diffusion/denoiser.h"
#include "diffusion/vp_schedule.h"

enum class SamplerMode {
    acting,           // no tapes, the weights read in place; backward unavailable
    acting_packed,    // no tapes, on the copy packed by prepare(); backward unavailable
    differentiable,   // one tape per step and the clamp masks kept for backward
};

class DdpmSampler {
public:
    DdpmSampler() = default;
    // schedule.steps must equal net.config().steps (asserted)
    DdpmSampler(const Denoiser& net, const VpSchedule& schedule, int max_batch, SamplerMode mode);

    int max_batch() const { return max_batch_; }
    SamplerMode mode() const { return mode_; }
    // floats of noise one call of B rows uses: steps x B x x_dim
    int noise_size(int B) const { return schedule_.steps * B * net_.x_dim(); }

    // x (B x x_dim) in [-1, 1], the chain run from noises drawn from rng; cond (B x cond_dim),
    // 1 <= B <= max_batch (acting_packed: packs params first, as prepare)
    void sample(const float* params, const float* cond, int B, Rng* rng, float* x);
    // the same with the noises given, noise (steps x B x x_dim) in the layout above
    void sample_with_noise(const float* params, const float* cond, int B, const float* noise,
                           float* x);

    // acting_packed: packs params (the store's values) for sample_prepared
    void prepare(const float* params);
    // acting_packed: sample() on the parameters of the last prepare()
    void sample_prepared(const float* cond, int B, Rng* rng, float* x);

    // differentiable mode, after a sample call with the same params: from dx (B x x_dim), the
    // gradient of a loss w.r.t. that call's output, adds (+=) the loss's parameter gradients
    // through every step into grads (the store's gradients)
    void backward(const float* params, float* grads, const float* dx);

private:
    // noise_ (steps x B x x_dim) drawn from rng, row-major
    void draw_noise(int B, Rng* rng);
    // the chain from the given noises: the denoiser on params (differentiable) or as the
    // acting denoiser's last set_params left it (params unused)
    void run(const float* params, const float* cond, int B, const float* noise, float* x);

    Denoiser net_;
    VpSchedule schedule_;
    int max_batch_ = 0;
    SamplerMode mode_ = SamplerMode::acting;
    int batch_ = 0;                    // rows of the last sample call
    ActingDenoiser acting_;            // acting modes
    std::vector<DenoiserTape> tapes_;  // differentiable: tape k records the k-th call (step
                                       // i = N-1-k)
    std::vector<int> steps_;           // differentiable: (max_batch) the step index of every row
    std::vector<float> noise_;         // (steps x max_batch x x_dim) draws of sample()
    std::vector<float> x_a_, x_b_;     // (max_batch x x_dim) the chain's state, ping-pong
    std::vector<float> x0_masks_;      // differentiable: (steps x max_batch x x_dim), block k:
                                       // 1 where the k-th call's x0 was not clipped, else 0
    std::vector<float> final_mask_;    // differentiable: (max_batch x x_dim) of the final clamp
    std::vector<float> grad_x_;        // (max_batch x x_dim) backward: d loss / d x of a step
    std::vector<float> d_eps_;         // (max_batch x x_dim) backward: d loss / d eps_theta
    std::vector<float> dx_net_;        // (max_batch x x_dim) backward: through the denoiser's x
};
