// HIRO's high level: a TD3 actor over relative (or absolute) subgoals, trained on manager
// transitions whose subgoals the off-policy correction relabels (spec algorithm.md §1).
#pragma once
#include <vector>

#include "rl/high_level.h"
#include "rl/hrl_shape.h"
#include "rl/manager_batch.h"
#include "rl/train_config.h"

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
    Td3 td3_;
    ManagerBatch batch_;
};
