// The HIDI high level (spec algorithm.md §2-§4) and its method variants: a conditional DDPM
// actor over the normalised subgoal x = g / bound in [-1, 1]^G, conditioned on the manager input
// [state, final goal], trained against the TD3 twin critic of §1 with
//   L = L_dm + psi L_gp + eta L_dpg,
// an EMA copy of the denoiser giving the critic's target subgoals, a sparse GP prior
// (gp/sparse_gp.h) from the manager input to the relabeled subgoal refit on an env-step
// schedule, and the uncertainty-guided selection rule at each decision. The reference semantics
// of one update are those of DiffusionManager and SGPR in shared/peers/e2e/hrl_torch.py, except
// that the GP here fits its hyperparameters and picks its inducing inputs by k-means++ (§3).
//
//   TrainConfig config;                       // method "hidi" and the spec's defaults
//   HidiManager manager(shape, config, controller.td3(), &rng);
//   manager.propose(input, /*explore=*/true, &rng, subgoal);     // input (S + goal_dim) -> (G)
//   HighStats st = manager.train(high_buffer, controller.td3(), 50, &rng);
//   manager.after_env_step(steps, &rng, &st);                    // refits the GP on schedule
//
// One manager iteration of train(), on a batch from the manager replay:
//   1. the HIRO correction relabels the stored subgoals (relative subgoals), as in HiroManager;
//   2. critic step on the relabeled subgoals, towards target subgoals
//      g2 = clamp(t(x2) + clamp(policy_noise z, +-noise_clip), +-bound), with t the EMA
//      denoiser's sample times bound (no gradients), or the target actor (hiro-gp);
//   3. actor step (actor_update): L_dm on the relabeled subgoals; g0 = a sample times bound,
//      drawn with gradients through all N denoiser calls; L_dpg = -mean Q1(s, g0) / mean |Q2(s, g0)|
//      (normaliser detached, Q1 and Q2 swapped with probability 0.5); L_gp (gp_prior_loss) at the
//      GP's predictive mean and variance for the batch, once the GP has been fitted; gradient
//      norm clip, Adam; then the EMA step when the update count u (from 1) is >= ema_start and
//      a multiple of ema_every;
//   4. polyak on the critic's target (in step 2's Adam pass: the same bits as after step 3);
//   5. the batch's (input, relabeled subgoal) pairs go into the GP's data ring (the most
//      recent gp_data pairs), which the GP fits on every gp_refit_every env steps once it holds
//      gp_inducing pairs. A failed fit keeps the previous posterior and is counted.
// Random draws of an iteration, in order: the batch, the correction's, the target chain's noises
// (N x B x G) and the smoothing normals (B x G); then the actor step's L_dm steps (B), L_dm
// noises (B x G), chain noises (N x B x G) and the swap (one uniform). hiro-gp draws only the
// smoothing normals, exactly as Td3::update.
//
// Selection (propose): with probability epsilon the GP mean mu*(s) (hidi, hiro-gp; only once the
// GP has been fitted) or a uniform subgoal in the bounds (hidi-eps), otherwise the actor's
// subgoal (a diffusion sample times bound, or the TD3 actor); exploration noise on top when
// exploring, clipped to the bounds. Evaluation (explore false) applies the same rule without
// noise when eval_selection is set, else always the actor's subgoal. A decision's diffusion
// chain runs on a packed copy of the actor (DdpmSampler::prepare: weights transposed, time
// embedding tabulated; the same bits), taken at the first decision after each actor update,
// load or write through actor_params(), so the decisions between two updates cost the chain
// alone.
//
// Every buffer is sized by the constructor (the replay batch on the first train call):
// propose, train and after_env_step allocate nothing afterwards. Checkpoint entries, P the
// prefix:
//   P/actor, P/actor_target     the denoiser and its EMA (diffusion/denoiser_file.h), or the
//                               hiro-gp actor and its target (nn/mlp_file.h)
//   P/actor_adam/{m, v, step}   f32 (n), f32 (n), i64 (1)
//   P/critic/...                TwinCritic entries (rl/td3.h)
//   P/counters                  i64 (4): actor updates, EMA steps, GP fits, GP fit failures
//   P/gp/...                    SparseGp entries (methods with a GP prior)
//   P/gp_data/{ring, x, y}      i64 (2) position and size; f64 (size x input); f64 (size x G)
// so a loaded copy continues bit for bit.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "diffusion/ddpm_sampler.h"
#include "diffusion/denoiser.h"
#include "diffusion/noise_loss.h"
#include "diffusion/vp_schedule.h"
#include "gp/sparse_gp.h"
#include "nn/adam.h"
#include "nn/mlp.h"
#include "nn/params.h"
#include "rl/high_level.h"
#include "rl/hrl_shape.h"
#include "rl/manager_batch.h"
#include "rl/td3.h"
#include "rl/train_config.h"

enum class SubgoalSelection {
    none,      // always the actor's subgoal
    gp_mean,   // the GP's predictive mean with probability epsilon
    uniform,   // a uniform subgoal in the bounds with probability epsilon
};

// what a --method asks of the high level (spec algorithm.md §4)
struct HidiVariant {
    bool diffusion = true;    // diffusion actor; false: the TD3 actor of §1 (hiro-gp)
    bool gp_prior = true;     // psi L_gp on the actor loss, the GP fits and its data
    SubgoalSelection selection = SubgoalSelection::gp_mean;
};

// the variant of hidi, hidi-a, hidi-b, hidi-eps or hiro-gp; false for any other name
bool hidi_variant(const std::string& method, HidiVariant* variant);

// the random draws of one diffusion actor step, given (tests fix them)
struct HidiActorDraws {
    const int* steps = nullptr;     // (B) L_dm step indices in [0, N)
    const float* eps = nullptr;     // (B x G) L_dm noises
    const float* chain = nullptr;   // (N x B x G) the sampled chain's noises (DdpmSampler layout)
    bool swap = false;              // L_dpg = -mean Q2 / mean |Q1| instead of -mean Q1 / mean |Q2|
};

// the terms of one actor loss
struct HidiActorLoss {
    double total = 0;      // L_dm + psi L_gp + eta L_dpg (hiro-gp: L_dpg + psi L_gp)
    double dm = 0;         // L_dm (0 for hiro-gp)
    double dpg = 0;        // -mean Qa / mean |Qb| (hiro-gp: -mean Q1)
    double gp = 0;         // L_gp, 0 until the GP has been fitted
    bool used_gp = false;  // whether L_gp was part of the loss
    // L2 norms of the actor gradient's two parts, before the clip: that of L_dm (0 for hiro-gp)
    // and that of eta L_dpg + psi L_gp through the chain (hiro-gp: L_dpg + psi L_gp)
    double dm_grad_norm = 0;
    double policy_grad_norm = 0;
};

// L_gp = (1/B) sum_b sum_d (g0_bd - mean_bd)^2 / (2 var_b), the Gaussian negative log
// predictive density (up to constants) of g0 (B x G) under the GP's mean (B x G) and variance
// (B); adds weight * dL_gp/dg0 = weight (g0_bd - mean_bd) / (B var_b) into d_g0 (B x G)
double gp_prior_loss(const float* g0, const double* mean, const double* var, int B, int G,
                     float weight, float* d_g0);

// L_dpg = -mean(qa) / mean(|qb|) of qa, qb (B), the normaliser treated as a constant; writes
// dq (B) = weight * dL_dpg/dqa
double dpg_loss(const float* qa, const float* qb, int B, float weight, float* dq);

class HidiManager : public HighLevel {
public:
    // config.method names the variant (hidi_variant); throws std::runtime_error for another
    // method or a bad configuration. From rng: the critics Q1 and Q2, then the actor; the EMA
    // (target) starts as a copy.
    HidiManager(const HrlShape& shape, const TrainConfig& config, const Td3& controller, Rng* rng);

    void propose(const float* input, bool explore, Rng* rng, float* subgoal) override;
    HighStats train(const HighReplayBuffer& buffer, const Td3& controller, int iterations,
                    Rng* rng) override;
    // refits the GP when steps is a multiple of gp_refit_every and the ring holds gp_inducing pairs
    void after_env_step(int64_t steps, Rng* rng, HighStats* stats) override;
    void save(TensorFileWriter* writer, const std::string& prefix) const override;
    // false with *error set, changing nothing, when an entry is missing or does not match
    bool load(const TensorFile& file, const std::string& prefix, std::string* error) override;
    void export_policy(TensorFileWriter* writer, const std::string& prefix) const override;

    // the pieces of an iteration (tests, benchmarks); x (B x (S + goal_dim)) manager inputs,
    // subgoal (B x G) relabeled subgoals, B <= the manager batch:
    // one actor step: draws from rng, actor_loss, gradient clip, Adam, the EMA / target step
    HidiActorLoss actor_update(const float* x, const float* subgoal, int B, Rng* rng);
    // the actor loss at the current parameters (draws unused by hiro-gp); leaves its gradient in
    // actor_params().grads(), zeroed first, and changes nothing else
    HidiActorLoss actor_loss(const float* x, const float* subgoal, int B, const HidiActorDraws& draws);
    // appends B pairs to the GP's data ring, overwriting the oldest (methods with a GP prior)
    void add_gp_pairs(const float* x, const float* subgoal, int B);
    // fits the GP on the ring's pairs (at least one); false, keeping the previous posterior and
    // counting the failure, when the fit fails (gp_error() says why)
    bool refit_gp(Rng* rng);

    const HidiVariant& variant() const { return variant_; }
    const Denoiser& denoiser() const { return denoiser_; }   // the diffusion actor
    const VpSchedule& schedule() const { return schedule_; }
    const Mlp& policy() const { return policy_; }            // the hiro-gp actor (tanh, x bound)
    // (writing through it makes the next decision repack the actor)
    ParamStore& actor_params() { decision_packed_at_ = -1; return actor_; }
    const ParamStore& actor_params() const { return actor_; }
    const ParamStore& target_params() const { return target_; }   // the EMA, or the target actor
    const Adam& actor_optimizer() const { return actor_adam_; }
    TwinCritic& critic() { return critic_; }
    const TwinCritic& critic() const { return critic_; }
    SparseGp* gp() { return gp_.get(); }                      // null without a GP prior
    int gp_pairs() const { return gp_size_; }
    int64_t updates() const { return updates_; }
    int64_t ema_updates() const { return ema_updates_; }
    int64_t gp_fits() const { return gp_fits_; }
    int64_t gp_fit_failures() const { return gp_failures_; }
    const std::string& gp_error() const { return gp_error_; }

private:
    // g (B x G) = the actor's subgoals for x (B x in): a diffusion sample from params (drawing
    // its noises from rng) times bound, or the TD3 actor at params
    void actor_subgoals(const float* params, const float* x, int B, Rng* rng, float* g);
    // g (G) = actor_subgoals of the current actor for one input x (in), the diffusion chain on
    // the decision sampler's packed copy of the actor, repacked when the actor has changed since
    void actor_decision(const float* x, Rng* rng, float* g);
    // g (B x G) = unit (B x G) times bound
    void scale_to_bounds(const float* unit, int B, float* g) const;
    // target_g_ (B x G): the smoothed target subgoals for x2 (B x in)
    void target_subgoals(const float* x2, int B, Rng* rng);
    // x_double_ (B x in) = x, then gp_mean_ (B x G) and gp_var_ (B) of the GP posterior
    void predict_gp(const float* x, int B);
    // the EMA step on its schedule (diffusion) or polyak on the target actor (hiro-gp)
    void update_target();

    HrlShape shape_;
    HidiVariant variant_;
    HidiConfig hidi_;
    int batch_size_, input_dim_;
    float policy_noise_, noise_clip_, tau_;
    TwinCritic critic_;
    ParamStore actor_, target_;    // the actor's parameters; the EMA or target copy
    Adam actor_adam_;
    // diffusion actor
    VpSchedule schedule_;
    Denoiser denoiser_;
    DdpmSampler acting_;           // (batch) no gradients: target subgoals
    DdpmSampler deciding_;         // (1) no gradients: decisions, on a packed copy of actor_
    int64_t decision_packed_at_ = -1;   // updates_ when deciding_ packed actor_; -1: stale
    DdpmSampler chain_;            // (batch) differentiable, for g0
    NoisePredictionLoss dm_;
    // hiro-gp actor
    Mlp policy_;
    MlpTape act_tape_, train_tape_;
    // GP prior and its data ring
    std::unique_ptr<SparseGp> gp_;
    std::vector<double> gp_x_;     // (gp_data x in) manager inputs
    std::vector<double> gp_y_;     // (gp_data x G) relabeled subgoals
    int gp_position_ = 0, gp_size_ = 0;
    std::string gp_error_;
    // counters (checkpointed)
    int64_t updates_ = 0, ema_updates_ = 0, gp_fits_ = 0, gp_failures_ = 0;
    // one iteration's data
    ManagerBatch batch_;
    std::vector<float> target_g_;      // (B x G) target subgoals
    std::vector<float> sample_;        // (B x G) a chain's output in [-1, 1]
    std::vector<float> x0_;            // (B x G) relabeled subgoals / bound
    std::vector<float> g0_;            // (B x G) the actor's subgoals in the loss
    std::vector<float> d_g0_;          // (B x G) dL/dg0, then dL/d(sample or tanh output)
    std::vector<float> q1_, q2_, dq_;  // (B)
    std::vector<float> dm_grads_;      // (actor size) the gradient of L_dm alone (diffusion)
    std::vector<double> x_double_;     // (B x in) GP queries
    std::vector<double> gp_mean_;      // (B x G)
    std::vector<double> gp_var_;       // (B)
    std::vector<int> draw_steps_;      // (B) draws of actor_update
    std::vector<float> draw_eps_;      // (B x G)
    std::vector<float> draw_chain_;    // (N x B x G)
};
