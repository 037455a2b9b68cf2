#include "rl/controller.h"

#include <algorithm>
#include <cmath>

Td3Config level_td3_config(const LevelConfig& level, int input_dim, int action_dim,
                           const std::vector<float>& bound) {
    Td3Config c;
    c.input_dim = input_dim;
    c.action_dim = action_dim;
    c.action_bound = bound;
    c.hidden = level.hidden;
    c.gamma = float(level.gamma);
    c.tau = float(level.tau);
    c.policy_noise = float(level.policy_noise);
    c.noise_clip = float(level.noise_clip);
    c.actor_lr = float(level.actor_lr);
    c.critic_lr = float(level.critic_lr);
    c.critic_weight_decay = float(level.critic_weight_decay);
    c.max_batch = level.batch;
    return c;
}

Controller::Controller(const HrlShape& shape, const LevelConfig& level, double intrinsic_scale, Rng* rng)
    : shape_(shape),
      intrinsic_scale_(intrinsic_scale),
      batch_size_(level.batch),
      td3_(level_td3_config(level, shape.low_input_dim(), shape.action_dim, shape.action_bound), rng),
      input_(size_t(shape.low_input_dim())) {}

void Controller::make_input(const float* obs, const float* subgoal, float* input) const {
    copy_zeroed(obs, shape_.state_dim, shape_.zeroed_index, input);
    std::copy(subgoal, subgoal + shape_.subgoal_dim, input + shape_.state_dim);
}

void Controller::act(const float* obs, const float* subgoal, bool explore, Rng* rng, float* action) {
    make_input(obs, subgoal, input_.data());
    td3_.act(input_.data(), 1, action);
    if (!explore) return;
    for (int a = 0; a < shape_.action_dim; ++a) {
        const float b = shape_.action_bound[size_t(a)];
        action[a] = std::clamp(action[a] + shape_.low_noise * rng->normal(), -b, b);
    }
}

void Controller::next_subgoal(const float* ag, const float* subgoal, const float* ag_next, float* next) const {
    for (int g = 0; g < shape_.subgoal_dim; ++g)
        next[g] = shape_.relative ? ag[g] + subgoal[g] - ag_next[g] : subgoal[g];
}

float Controller::intrinsic_reward(const float* ag, const float* subgoal, const float* ag_next,
                                   const float* action) const {
    double sq = 0;
    if (shape_.relative) {
        for (int g = 0; g < shape_.subgoal_dim; ++g) {
            const double d = double(ag[g]) + subgoal[g] - ag_next[g];
            sq += d * d;
        }
        return float(-intrinsic_scale_ * std::sqrt(sq));
    }
    double act_sq = 0;
    for (int g = 0; g < shape_.subgoal_dim; ++g) {
        const double d = double(ag_next[g]) - subgoal[g];
        sq += d * d;
    }
    for (int a = 0; a < shape_.action_dim; ++a) act_sq += double(action[a]) * action[a];
    return float(intrinsic_scale_ * 0.1 * (-sq - 1e-4 * act_sq));
}

LowStats Controller::train(const LowReplayBuffer& buffer, int iterations, Rng* rng) {
    LowStats stats;
    if (buffer.size() == 0) return stats;
    if (batch_.index.empty()) batch_ = buffer.make_batch(batch_size_);
    for (int it = 0; it < iterations; ++it) {
        buffer.sample(batch_size_, rng, &batch_);
        const Td3Stats s = td3_.update({batch_.x.data(), batch_.a.data(), batch_.r.data(), batch_.x2.data(),
                                        batch_.done.data(), batch_size_},
                                       rng);
        stats.critic_loss += s.critic_loss;
        stats.actor_loss += s.actor_loss;
        stats.mean_q += s.mean_q1;
        ++stats.iterations;
    }
    return stats;
}
