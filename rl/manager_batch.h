// One sampled batch of manager transitions, ready for a high level's update: the manager inputs
// x = [state | goal] and x2 = [next state | goal] (the manager's zeroed indices set to 0), and the
// subgoals to train on, relabeled by the HIRO off-policy correction when the run corrects them
// (relative subgoals). Every high level samples through it; buffers are sized once.
//
//   ManagerBatch batch(shape, config, controller);
//   batch.sample(buffer, controller, &rng, &stats);
//   critic.update(batch.x(), batch.subgoals(), batch.transitions().reward.data(), batch.x2(), ...);
#pragma once
#include <vector>

#include "rl/high_level.h"
#include "rl/hiro_correction.h"
#include "rl/hrl_shape.h"
#include "rl/replay_buffer.h"
#include "rl/train_config.h"

class ManagerBatch {
public:
    ManagerBatch() = default;
    ManagerBatch(const HrlShape& shape, const TrainConfig& config, const Td3& controller);

    // draws size() transitions from buffer and relabels their subgoals with controller; adds
    // the relabeled subgoals that differ from the stored ones to stats->relabeled_changed
    void sample(const HighReplayBuffer& buffer, const Td3& controller, Rng* rng, HighStats* stats);

    int size() const { return batch_size_; }                   // B
    const float* x() const { return x_.data(); }               // (B x (S + goal_dim))
    const float* x2() const { return x2_.data(); }             // (B x (S + goal_dim))
    const float* subgoals() const { return subgoals_; }        // (B x G) relabeled or stored
    const HighBatch& transitions() const { return batch_; }    // rewards, done flags, ...

private:
    HrlShape shape_;
    bool correct_ = false;
    int batch_size_ = 0;
    HiroCorrection correction_;
    HighBatch batch_;
    std::vector<float> x_, x2_;        // (B x (S + goal_dim))
    std::vector<float> relabeled_;     // (B x G)
    std::vector<int> chosen_;          // (B)
    const float* subgoals_ = nullptr;
};
