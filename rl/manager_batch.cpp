#include "rl/manager_batch.h"

#include <algorithm>

namespace {

// the correction's settings for a run
HiroCorrectionConfig correction_config(const HrlShape& shape, const TrainConfig& config) {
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

}  // namespace

ManagerBatch::ManagerBatch(const HrlShape& shape, const TrainConfig& config, const Td3& controller)
    : shape_(shape),
      correct_(config.correction && shape.relative),
      batch_size_(config.high.batch),
      x_(size_t(config.high.batch) * shape.high_input_dim()),
      x2_(size_t(config.high.batch) * shape.high_input_dim()),
      relabeled_(size_t(config.high.batch) * shape.subgoal_dim),
      chosen_(size_t(config.high.batch)) {
    if (correct_) correction_ = HiroCorrection(correction_config(shape, config), controller);
}

void ManagerBatch::sample(const HighReplayBuffer& buffer, const Td3& controller, Rng* rng, HighStats* stats) {
    if (batch_.index.empty()) batch_ = buffer.make_batch(batch_size_);
    const int B = batch_size_, S = shape_.state_dim, D = shape_.goal_dim, in = S + D;
    buffer.sample(B, rng, &batch_);
    for (int b = 0; b < B; ++b) {
        copy_zeroed(batch_.state.row(b), S, shape_.manager_zeroed_index, x_.data() + size_t(b) * in);
        copy_zeroed(batch_.next_state.row(b), S, shape_.manager_zeroed_index, x2_.data() + size_t(b) * in);
        std::copy(batch_.goal.row(b), batch_.goal.row(b) + D, x_.data() + size_t(b) * in + S);
        std::copy(batch_.goal.row(b), batch_.goal.row(b) + D, x2_.data() + size_t(b) * in + S);
    }
    subgoals_ = batch_.subgoal.data();
    if (!correct_) return;
    correction_.relabel(controller, subgoals_, batch_.next_state.data(), batch_.states.data(),
                        batch_.actions.data(), B, rng, relabeled_.data(), chosen_.data());
    for (int b = 0; b < B; ++b) stats->relabeled_changed += chosen_[size_t(b)] != 0;
    subgoals_ = relabeled_.data();
}
