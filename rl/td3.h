// TD3 as both levels of the framework train it (spec algorithm.md §1; the reference semantics
// are those of the PyTorch peer shared/peers/e2e/hrl_torch.py): an actor x -> tanh(.) * bound,
// twin critics (x, a) -> Q with target copies, Huber TD loss, Adam (critic weight decay), one
// actor step through Q1 and polyak targets every iteration.
//
//   Td3Config cfg;
//   cfg.input_dim = 32; cfg.action_dim = 8; cfg.action_bound.assign(8, 30.0f); cfg.gamma = 0.95f;
//   Rng rng(1);
//   Td3 td3(cfg, &rng);                       // PyTorch default init from rng
//   td3.act(x, 1, a);                         // x (1 x 32) -> a (1 x 8)
//   Td3Stats st = td3.update({x, a, r, x2, done, 128}, &rng);
//
// The twin critic is its own class so that another high level (the diffusion actor) reuses it:
// TwinCritic::update is one critic step from given next actions, q_values and action_gradient
// give Q and dQ/da for an actor loss computed outside.
//
// Every buffer (tapes, concatenations, gradients) is sized once for max_batch rows: update,
// act and the critic calls allocate nothing. With two OpenMP threads, update runs independent
// pieces side by side (target action and policy forward; Q1 and Q2; each layer's weight and
// input gradients; halves of the Adam steps; nn/two_tasks.h), with the same bits as on one. Checkpoints (save / load under a prefix) hold the
// networks, their targets, the Adam moments and step counts: a loaded copy continues bit for
// bit. Entries, with P the prefix:
//   P/actor, P/actor_target                Mlp entries (nn/mlp_file.h)
//   P/actor_adam/{m, v, step}              f32 (n), f32 (n), i64 (1)
//   P/critic/{q1, q2, target_q1, target_q2} Mlp entries
//   P/critic/adam/{m, v, step}
#pragma once
#include <string>
#include <vector>

#include "core/rng.h"
#include "core/tensor_file.h"
#include "nn/adam.h"
#include "nn/mlp.h"
#include "nn/params.h"

struct Td3Config {
    int input_dim = 0;
    int action_dim = 0;
    std::vector<float> action_bound;   // (action_dim) actor output = tanh * bound
    int hidden = 300;                  // width of the two hidden layers (ReLU)
    float gamma = 0.99f;
    float tau = 0.005f;                // polyak rate of every target
    float policy_noise = 0.2f;         // target smoothing noise std, in action units
    float noise_clip = 0.5f;           // and its clip, in action units
    float actor_lr = 1e-4f;
    float critic_lr = 1e-3f;
    float critic_weight_decay = 1e-4f;
    int max_batch = 128;               // rows of every update and of one act chunk
};

// one batch of transitions, B <= max_batch rows
struct TransitionBatch {
    const float* x = nullptr;      // (B x input_dim)
    const float* a = nullptr;      // (B x action_dim)
    const float* r = nullptr;      // (B)
    const float* x2 = nullptr;     // (B x input_dim)
    const float* done = nullptr;   // (B) 1 ends the bootstrap
    int B = 0;
};

struct CriticStats {
    float loss = 0;          // Huber(Q1, y) + Huber(Q2, y)
    float mean_q1 = 0;       // mean Q1(x, a) before the step
    float mean_target = 0;   // mean y
};

struct Td3Stats {
    float critic_loss = 0;
    float actor_loss = 0;    // -mean Q1(x, pi(x)), after the critic step
    float mean_q1 = 0;
    float mean_target = 0;
};

// twin critics (input_dim + action_dim) -> hidden -> hidden -> 1 in one ParamStore trained by one
// Adam (like a torch module holding both), with a target copy
class TwinCritic {
public:
    TwinCritic() = default;
    // reads input_dim, action_dim, hidden, gamma, tau, critic_lr, critic_weight_decay,
    // max_batch; PyTorch default init of Q1 then Q2 from rng. Throws std::runtime_error on bad
    // sizes.
    TwinCritic(const Td3Config& config, Rng* rng);

    // one critic step: y = r + gamma (1 - done) min(Q1', Q2')(x2, a2), Huber on both critics,
    // Adam. x, x2 (B x input_dim), a, a2 (B x action_dim), r, done (B). With
    // soft_update_target the target moves too, in Adam's pass over the parameters (the bits of
    // calling soft_update_target() afterwards).
    CriticStats update(const float* x, const float* a, const float* r, const float* x2,
                       const float* done, const float* a2, int B, bool soft_update_target = false);

    // Q1 and Q2 (B) of (x (B x input_dim), a (B x action_dim)); q2 may be null (then Q2 is not
    // run). The activations stay on the tapes for action_gradient.
    void q_values(const float* x, const float* a, int B, float* q1, float* q2);
    // da (B x action_dim) = dq_b * dQ/da for each row of the last q_values call, through Q1
    // (critic 0) or Q2 (critic 1; q_values must have run it); dq (B). No parameter gradients.
    void action_gradient(int critic, const float* dq, float* da);

    // target = (1 - tau) target + tau critic
    void soft_update_target();

    void save(TensorFileWriter* writer, const std::string& prefix) const;
    // false with *error set, changing nothing, when an entry is missing or does not match
    bool load(const TensorFile& file, const std::string& prefix, std::string* error);

    const Mlp& q1() const { return q1_; }
    const Mlp& q2() const { return q2_; }
    ParamStore& params() { return params_; }            // both critics
    ParamStore& target_params() { return target_; }
    const ParamStore& params() const { return params_; }
    const ParamStore& target_params() const { return target_; }
    const Adam& optimizer() const { return adam_; }

private:
    // xa (B x (input_dim + action_dim)) = [x | a]
    void concat(const float* x, const float* a, int B);

    int input_dim_ = 0, action_dim_ = 0, max_batch_ = 0;
    float gamma_ = 0, tau_ = 0;
    ParamStore params_, target_;
    Mlp q1_, q2_;
    Adam adam_;
    MlpTape tape1_, tape2_;   // (max_batch) of Q1, Q2
    std::vector<float> xa_;   // (max_batch x (input_dim + action_dim))
    std::vector<float> y_;    // (max_batch) TD targets
    std::vector<float> dq1_;  // (max_batch)
    std::vector<float> dq2_;  // (max_batch)
};

class Td3 {
public:
    Td3() = default;
    // PyTorch default init: critics, then actor, from rng; targets are copies. Throws
    // std::runtime_error on a bad config.
    Td3(const Td3Config& config, Rng* rng);

    const Td3Config& config() const { return config_; }

    // a (B x action_dim) = pi(x), x (B x input_dim), any B (chunks of max_batch rows)
    void act(const float* x, int B, float* a);

    // one TD3 iteration: target action with smoothing noise drawn from rng ((B x action_dim)
    // normals, row by row), critic step, actor step, polyak on actor and critic targets (each
    // in its optimiser's pass)
    Td3Stats update(const TransitionBatch& batch, Rng* rng);
    // the same with the raw N(0, 1) draws of the target noise given, (B x action_dim)
    Td3Stats update_with_noise(const TransitionBatch& batch, const float* target_noise);

    // the pieces of update:
    // a2 (B x action_dim) = clamp(pi'(x2) + clamp(policy_noise z, +-noise_clip), +-bound)
    void target_action(const float* x2, const float* z, int B, float* a2);
    // one actor step on -mean Q1(x, pi(x)), x (B x input_dim); returns that loss. With
    // soft_update_target the actor target moves too, in Adam's pass (the bits of calling
    // soft_update_actor_target() afterwards).
    float actor_update(const float* x, int B, bool soft_update_target = false);
    void soft_update_actor_target();

    TwinCritic& critic() { return critic_; }
    const TwinCritic& critic() const { return critic_; }
    const Mlp& actor() const { return actor_; }
    ParamStore& actor_params() { return actor_params_; }
    ParamStore& actor_target_params() { return actor_target_; }
    const ParamStore& actor_params() const { return actor_params_; }
    const ParamStore& actor_target_params() const { return actor_target_; }
    const Adam& actor_optimizer() const { return actor_adam_; }

    void save(TensorFileWriter* writer, const std::string& prefix) const;
    // false with *error set, changing nothing, when an entry is missing or does not match
    bool load(const TensorFile& file, const std::string& prefix, std::string* error);

private:
    // a (B x action_dim) = the tape's tanh output (B x action_dim) times the bound
    void scale_by_bound(const float* t, int B, float* a) const;
    // actor_update after its forward at x has been recorded on policy_tape_
    float actor_step(const float* x, int B, bool soft_update_target);

    Td3Config config_;
    TwinCritic critic_;
    ParamStore actor_params_, actor_target_;
    Mlp actor_;
    Adam actor_adam_;
    MlpTape act_tape_;           // (max_batch) for act
    MlpTape train_tape_;         // (max_batch) for the target action
    MlpTape policy_tape_;        // (max_batch) for the actor step
    std::vector<float> noise_;   // (max_batch x action_dim) draws of update
    std::vector<float> a_;       // (max_batch x action_dim) target or policy actions
    std::vector<float> q_;       // (max_batch) Q1 of the policy actions
    std::vector<float> dq_;      // (max_batch)
    std::vector<float> da_;      // (max_batch x action_dim)
};
