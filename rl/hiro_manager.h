// HIRO's high level: a TD3 actor over relative (or absolute) subgoals, trained on manager
// transitions whose subgoals the off-policy correction relabels (spec algorithm.md §1).
#pragma once
#include <vector>

#include "rl/hiro_correction.h"
#include "rl/high_level.h"
#include "rl/hrl_shape.h"
#include "rl/train_config.h"

// the correction's settings for a run (used by every high level that relabels)
HiroCorrectionConfig hiro_correction_config(const HrlShape& shape, const TrainConfig& config);

// x (B x (S + goal_dim)) = [state with the manager's zeroed indices set to 0 | goal] of a batch,
// and x2 the same for the next states
void manager_inputs(const HrlShape& shape, const HighBatch& batch, int B, float* x, float* x2);

class HiroManager : public HighLevel {
public:
    HiroManager(const HrlShape& shape, const TrainConfig& config, const Td3& controller, Rng* rng);

    void propose(const float* input, bool explore, Rng* rng, float* subgoal) override;
    HighStats train(const HighReplayBuffer& buffer, const Td3& controller, int iterations,
                    Rng* rng) override;
    void save(TensorFileWriter* writer, const std::string& prefix) const override;
    bool load(const TensorFile& file, const std::string& prefix, std::string* error) override;
    void export_policy(TensorFileWriter* writer, const std::string& prefix) const override;

private:
    HrlShape shape_;
    bool correct_;
    int batch_size_;
    Td3 td3_;
    HiroCorrection correction_;
    HighBatch batch_;
    std::vector<float> x_, x2_;        // (B x (S + goal_dim)) manager inputs
    std::vector<float> relabeled_;     // (B x G)
    std::vector<int> chosen_;          // (B)
};
