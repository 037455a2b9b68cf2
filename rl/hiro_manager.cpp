#include "rl/hiro_manager.h"

#include <algorithm>

#include "diffusion/policy.h"
#include "nn/mlp_file.h"
#include "rl/controller.h"

HiroCorrectionConfig hiro_correction_config(const HrlShape& shape, const TrainConfig& config) {
    HiroCorrectionConfig c;
    c.state_dim = shape.state_dim;
    c.action_dim = shape.action_dim;
    c.segment_length = shape.c;
    c.goal_index = shape.goal_index;
    c.zeroed_index = shape.zeroed_index;
    c.subgoal_bound = shape.subgoal_bound;
    c.draws = config.correction_draws;
    c.draw_std = float(config.correction_sigma);
    c.max_batch = config.high.batch;
    return c;
}

void manager_inputs(const HrlShape& shape, const HighBatch& batch, int B, float* x, float* x2) {
    const int S = shape.state_dim, D = shape.goal_dim, in = S + D;
    for (int b = 0; b < B; ++b) {
        copy_zeroed(batch.state.row(b), S, shape.manager_zeroed_index, x + size_t(b) * in);
        copy_zeroed(batch.next_state.row(b), S, shape.manager_zeroed_index, x2 + size_t(b) * in);
        std::copy(batch.goal.row(b), batch.goal.row(b) + D, x + size_t(b) * in + S);
        std::copy(batch.goal.row(b), batch.goal.row(b) + D, x2 + size_t(b) * in + S);
    }
}

HiroManager::HiroManager(const HrlShape& shape, const TrainConfig& config, const Td3& controller, Rng* rng)
    : shape_(shape),
      correct_(config.correction && shape.relative),
      batch_size_(config.high.batch),
      td3_(level_td3_config(config.high, shape.high_input_dim(), shape.subgoal_dim, shape.subgoal_bound), rng),
      x_(size_t(config.high.batch) * shape.high_input_dim()),
      x2_(size_t(config.high.batch) * shape.high_input_dim()),
      relabeled_(size_t(config.high.batch) * shape.subgoal_dim),
      chosen_(size_t(config.high.batch)) {
    if (correct_) correction_ = HiroCorrection(hiro_correction_config(shape, config), controller);
}

void HiroManager::propose(const float* input, bool explore, Rng* rng, float* subgoal) {
    td3_.act(input, 1, subgoal);
    if (!explore) return;
    for (int g = 0; g < shape_.subgoal_dim; ++g) {
        const float b = shape_.subgoal_bound[size_t(g)];
        subgoal[g] = std::clamp(subgoal[g] + shape_.high_noise * rng->normal(), -b, b);
    }
}

HighStats HiroManager::train(const HighReplayBuffer& buffer, const Td3& controller, int iterations, Rng* rng) {
    HighStats stats;
    if (buffer.size() == 0) return stats;
    if (batch_.index.empty()) batch_ = buffer.make_batch(batch_size_);
    const int B = batch_size_;
    for (int it = 0; it < iterations; ++it) {
        buffer.sample(B, rng, &batch_);
        manager_inputs(shape_, batch_, B, x_.data(), x2_.data());
        const float* subgoals = batch_.subgoal.data();
        if (correct_) {
            correction_.relabel(controller, subgoals, batch_.next_state.data(), batch_.states.data(),
                                batch_.actions.data(), B, rng, relabeled_.data(), chosen_.data());
            for (int b = 0; b < B; ++b) stats.relabeled_changed += chosen_[size_t(b)] != 0;
            subgoals = relabeled_.data();
        }
        const Td3Stats s =
            td3_.update({x_.data(), subgoals, batch_.reward.data(), x2_.data(), batch_.done.data(), B}, rng);
        stats.critic_loss += s.critic_loss;
        stats.actor_loss += s.actor_loss;
        stats.mean_q += s.mean_q1;
        ++stats.iterations;
    }
    return stats;
}

void HiroManager::save(TensorFileWriter* writer, const std::string& prefix) const { td3_.save(writer, prefix); }

void HiroManager::export_policy(TensorFileWriter* writer, const std::string& prefix) const {
    const int64_t kind[3] = {kHighTd3, kSelectNone, 0};
    writer->add_i64(prefix + "/kind", kind, {3});
    const double epsilon = 0.0;
    writer->add_f64(prefix + "/epsilon", &epsilon, {1});
    mlp_export(td3_.actor(), td3_.actor_params().values(), prefix + "/actor", writer);
}

bool HiroManager::load(const TensorFile& file, const std::string& prefix, std::string* error) {
    return td3_.load(file, prefix, error);
}
