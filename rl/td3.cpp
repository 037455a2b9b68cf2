#include "rl/td3.h"

#include <cassert>
#include <cstring>
#include <stdexcept>

#include "nn/loss.h"
#include "nn/mlp_file.h"
#include "nn/two_tasks.h"

namespace {

void check_config(const Td3Config& c) {
    if (c.input_dim <= 0 || c.action_dim <= 0)
        throw std::runtime_error("Td3: input_dim and action_dim must be positive (got " +
                                 std::to_string(c.input_dim) + ", " +
                                 std::to_string(c.action_dim) + ")");
    if (c.hidden <= 0) throw std::runtime_error("Td3: hidden must be positive");
    if (c.max_batch <= 0) throw std::runtime_error("Td3: max_batch must be positive");
}


}  // namespace

// ---- TwinCritic

TwinCritic::TwinCritic(const Td3Config& config, Rng* rng)
    : input_dim_(config.input_dim), action_dim_(config.action_dim),
      max_batch_(config.max_batch), gamma_(config.gamma), tau_(config.tau) {
    check_config(config);
    const int in = input_dim_ + action_dim_;
    q1_ = Mlp({in, config.hidden, config.hidden, 1}, Activation::relu, Activation::none, &params_);
    q2_ = Mlp({in, config.hidden, config.hidden, 1}, Activation::relu, Activation::none, &params_);
    q1_.init_default(params_.values(), rng);
    q2_.init_default(params_.values(), rng);
    target_ = params_;
    adam_ = Adam(params_.size(), AdamConfig{config.critic_lr, 0.9, 0.999, 1e-8,
                                            config.critic_weight_decay});
    tape1_ = MlpTape(q1_, max_batch_);
    tape2_ = MlpTape(q2_, max_batch_);
    xa_.assign(size_t(max_batch_) * size_t(in), 0.0f);
    y_.assign(size_t(max_batch_), 0.0f);
    dq1_.assign(size_t(max_batch_), 0.0f);
    dq2_.assign(size_t(max_batch_), 0.0f);
}

void TwinCritic::concat(const float* x, const float* a, int B) {
    const int in = input_dim_ + action_dim_;
    for (int b = 0; b < B; ++b) {
        float* row = xa_.data() + size_t(b) * size_t(in);
        std::memcpy(row, x + size_t(b) * size_t(input_dim_), size_t(input_dim_) * sizeof(float));
        std::memcpy(row + input_dim_, a + size_t(b) * size_t(action_dim_),
                    size_t(action_dim_) * sizeof(float));
    }
}

CriticStats TwinCritic::update(const float* x, const float* a, const float* r, const float* x2,
                               const float* done, const float* a2, int B, bool soft_update_target) {
    assert(B > 0 && B <= max_batch_);
    // TD targets from the target critics at (x2, a2); Q1 and Q2 (each with its own tape and its
    // own range of the stores) run on two threads when the caller has them
    concat(x2, a2, B);
    run_two_tasks([&](int critic) {
        if (critic == 0) q1_.forward(target_.values(), xa_.data(), B, &tape1_);
        else q2_.forward(target_.values(), xa_.data(), B, &tape2_);
    });
    const float* q1t = tape1_.output();
    const float* q2t = tape2_.output();
    double sum_y = 0.0;
    for (int b = 0; b < B; ++b) {
        const float q_min = q2t[b] < q1t[b] ? q2t[b] : q1t[b];
        y_[size_t(b)] = r[b] + (gamma_ * (1.0f - done[b])) * q_min;
        sum_y += y_[size_t(b)];
    }
    // both critics at (x, a), Huber against y, gradients and one Adam step on both. Q1 and Q2
    // own disjoint ranges of the store: each writes its own gradients (no zeroing) and takes
    // its range of the step right after them, while they are in cache
    concat(x, a, B);
    float losses[2];
    adam_.begin_step();
    run_two_tasks([&](int critic) {
        const Mlp& net = critic == 0 ? q1_ : q2_;
        MlpTape* tape = critic == 0 ? &tape1_ : &tape2_;
        float* dq = critic == 0 ? dq1_.data() : dq2_.data();
        const float* q = net.forward(params_.values(), xa_.data(), B, tape);
        losses[critic] = huber_loss(q, y_.data(), B, 1.0f, dq);
        net.backward(params_.values(), params_.grads(), tape, dq, nullptr,
                     MlpBackwardOptions{true, 0, -1});
        adam_.update_range(&params_, net.param_offset(), net.param_count(), tau_,
                           soft_update_target ? &target_ : nullptr);
    });
    const float* q1 = tape1_.output();
    double sum_q1 = 0.0;
    for (int b = 0; b < B; ++b) sum_q1 += q1[b];

    CriticStats s;
    s.loss = losses[0] + losses[1];
    s.mean_q1 = float(sum_q1 / B);
    s.mean_target = float(sum_y / B);
    return s;
}

void TwinCritic::q_values(const float* x, const float* a, int B, float* q1, float* q2) {
    assert(B > 0 && B <= max_batch_);
    concat(x, a, B);
    std::memcpy(q1, q1_.forward(params_.values(), xa_.data(), B, &tape1_), size_t(B) * sizeof(float));
    if (q2)
        std::memcpy(q2, q2_.forward(params_.values(), xa_.data(), B, &tape2_),
                    size_t(B) * sizeof(float));
}

void TwinCritic::action_gradient(int critic, const float* dq, float* da) {
    assert(critic == 0 || critic == 1);
    const Mlp& net = critic == 0 ? q1_ : q2_;
    MlpTape* tape = critic == 0 ? &tape1_ : &tape2_;
    // the action columns of d[x | a] only
    net.backward(params_.values(), nullptr, tape, dq, da,
                 MlpBackwardOptions{false, input_dim_, input_dim_ + action_dim_});
}

void TwinCritic::soft_update_target() { polyak_update(params_, tau_, &target_); }

void TwinCritic::save(TensorFileWriter* writer, const std::string& prefix) const {
    mlp_export(q1_, params_.values(), prefix + "/q1", writer);
    mlp_export(q2_, params_.values(), prefix + "/q2", writer);
    mlp_export(q1_, target_.values(), prefix + "/target_q1", writer);
    mlp_export(q2_, target_.values(), prefix + "/target_q2", writer);
    adam_save(adam_, prefix + "/adam", writer);
}

bool TwinCritic::load(const TensorFile& file, const std::string& prefix, std::string* error) {
    // everything into copies first, so a failure changes nothing
    ParamStore params = params_, target = target_;
    Adam adam = adam_;
    if (!mlp_import(q1_, file, prefix + "/q1", params.values(), error) ||
        !mlp_import(q2_, file, prefix + "/q2", params.values(), error) ||
        !mlp_import(q1_, file, prefix + "/target_q1", target.values(), error) ||
        !mlp_import(q2_, file, prefix + "/target_q2", target.values(), error) ||
        !adam_load(file, prefix + "/adam", &adam, error))
        return false;
    params_ = params;
    target_ = target;
    adam_ = adam;
    return true;
}

// ---- Td3

Td3::Td3(const Td3Config& config, Rng* rng) : config_(config) {
    check_config(config);
    if (int(config.action_bound.size()) != config.action_dim)
        throw std::runtime_error("Td3: action_bound has " +
                                 std::to_string(config.action_bound.size()) +
                                 " entries, action_dim is " + std::to_string(config.action_dim));
    for (float b : config.action_bound)
        if (!(b > 0.0f)) throw std::runtime_error("Td3: every action bound must be positive");
    // critics first, then the actor, as the reference builds them
    critic_ = TwinCritic(config, rng);
    actor_ = Mlp({config.input_dim, config.hidden, config.hidden, config.action_dim},
                 Activation::relu, Activation::tanh, &actor_params_);
    actor_.init_default(actor_params_.values(), rng);
    actor_target_ = actor_params_;
    actor_adam_ = Adam(actor_params_.size(), AdamConfig{config.actor_lr, 0.9, 0.999, 1e-8, 0.0});
    act_tape_ = MlpTape(actor_, config.max_batch);
    train_tape_ = MlpTape(actor_, config.max_batch);
    policy_tape_ = MlpTape(actor_, config.max_batch);
    const size_t rows = size_t(config.max_batch);
    const size_t actions = rows * size_t(config.action_dim);
    noise_.assign(actions, 0.0f);
    a_.assign(actions, 0.0f);
    q_.assign(rows, 0.0f);
    dq_.assign(rows, 0.0f);
    da_.assign(actions, 0.0f);
}

void Td3::scale_by_bound(const float* t, int B, float* a) const {
    const int A = config_.action_dim;
    const float* bound = config_.action_bound.data();
    for (int b = 0; b < B; ++b)
        for (int j = 0; j < A; ++j) a[size_t(b) * A + j] = t[size_t(b) * A + j] * bound[j];
}

void Td3::act(const float* x, int B, float* a) {
    const int chunk = config_.max_batch;
    for (int r = 0; r < B; r += chunk) {
        const int rows = B - r < chunk ? B - r : chunk;
        const float* t = actor_.forward(actor_params_.values(), x + size_t(r) * config_.input_dim,
                                        rows, &act_tape_);
        scale_by_bound(t, rows, a + size_t(r) * config_.action_dim);
    }
}

void Td3::target_action(const float* x2, const float* z, int B, float* a2) {
    assert(B > 0 && B <= config_.max_batch);
    const int A = config_.action_dim;
    const float* t = actor_.forward(actor_target_.values(), x2, B, &train_tape_);
    for (int b = 0; b < B; ++b)
        for (int j = 0; j < A; ++j) {
            const size_t i = size_t(b) * A + j;
            const float bound = config_.action_bound[size_t(j)];
            float noise = z[i] * config_.policy_noise;
            noise = noise < -config_.noise_clip ? -config_.noise_clip
                                                : (noise > config_.noise_clip ? config_.noise_clip : noise);
            const float v = t[i] * bound + noise;
            a2[i] = v < -bound ? -bound : (v > bound ? bound : v);
        }
}

float Td3::actor_update(const float* x, int B, bool soft_update_target) {
    assert(B > 0 && B <= config_.max_batch);
    actor_.forward(actor_params_.values(), x, B, &policy_tape_);
    return actor_step(x, B, soft_update_target);
}

float Td3::actor_step(const float* x, int B, bool soft_update_target) {
    const int A = config_.action_dim;
    // policy actions (the forward on policy_tape_) and their Q1
    scale_by_bound(policy_tape_.output(), B, a_.data());
    critic_.q_values(x, a_.data(), B, q_.data(), nullptr);
    double sum_q = 0.0;
    for (int b = 0; b < B; ++b) sum_q += q_[size_t(b)];
    // d(-mean Q1)/da through Q1, then through the bound to the tanh output
    const float dq = -1.0f / float(B);
    for (int b = 0; b < B; ++b) dq_[size_t(b)] = dq;
    critic_.action_gradient(0, dq_.data(), da_.data());
    for (int b = 0; b < B; ++b)
        for (int j = 0; j < A; ++j) da_[size_t(b) * A + j] *= config_.action_bound[size_t(j)];
    // actor gradients (written, no zeroing) and one Adam step
    actor_.backward(actor_params_.values(), actor_params_.grads(), &policy_tape_, da_.data(),
                    nullptr, MlpBackwardOptions{true, 0, -1});
    if (soft_update_target) actor_adam_.step(&actor_params_, config_.tau, &actor_target_);
    else actor_adam_.step(&actor_params_);
    return float(-sum_q / B);
}

void Td3::soft_update_actor_target() { polyak_update(actor_params_, config_.tau, &actor_target_); }

Td3Stats Td3::update_with_noise(const TransitionBatch& batch, const float* target_noise) {
    const int B = batch.B;
    assert(B > 0 && B <= config_.max_batch);
    // the target action and the policy's forward at x (the actor does not change before its own
    // step) are independent: two threads when the caller has them
    run_two_tasks([&](int task) {
        if (task == 0) target_action(batch.x2, target_noise, B, a_.data());
        else actor_.forward(actor_params_.values(), batch.x, B, &policy_tape_);
    });
    // the critic target is read only by this critic step and the actor target only by
    // target_action, so both move in their optimiser's pass
    const CriticStats c =
        critic_.update(batch.x, batch.a, batch.r, batch.x2, batch.done, a_.data(), B, true);
    Td3Stats s;
    s.actor_loss = actor_step(batch.x, B, true);
    s.critic_loss = c.loss;
    s.mean_q1 = c.mean_q1;
    s.mean_target = c.mean_target;
    return s;
}

Td3Stats Td3::update(const TransitionBatch& batch, Rng* rng) {
    assert(batch.B > 0 && batch.B <= config_.max_batch);
    const size_t n = size_t(batch.B) * size_t(config_.action_dim);
    for (size_t i = 0; i < n; ++i) noise_[i] = rng->normal();
    return update_with_noise(batch, noise_.data());
}

void Td3::save(TensorFileWriter* writer, const std::string& prefix) const {
    mlp_export(actor_, actor_params_.values(), prefix + "/actor", writer);
    mlp_export(actor_, actor_target_.values(), prefix + "/actor_target", writer);
    adam_save(actor_adam_, prefix + "/actor_adam", writer);
    critic_.save(writer, prefix + "/critic");
}

bool Td3::load(const TensorFile& file, const std::string& prefix, std::string* error) {
    // the actor into copies, then the critic (which commits only on success), then the actor
    ParamStore params = actor_params_, target = actor_target_;
    Adam adam = actor_adam_;
    if (!mlp_import(actor_, file, prefix + "/actor", params.values(), error) ||
        !mlp_import(actor_, file, prefix + "/actor_target", target.values(), error) ||
        !adam_load(file, prefix + "/actor_adam", &adam, error) ||
        !critic_.load(file, prefix + "/critic", error))
        return false;
    actor_params_ = params;
    actor_target_ = target;
    actor_adam_ = adam;
    return true;
}
