// The high level (manager) the trainer drives: it proposes a subgoal every c steps and trains
// on the manager replay, relabeling stored subgoals with the controller when it corrects them.
// HIRO's TD3 manager (rl/hiro_manager.h) implements it; other high levels (a diffusion actor
// with a GP prior) implement the same calls, so the controller and the loop never change.
#pragma once
#include <string>

#include "core/rng.h"
#include "core/tensor_file.h"
#include "rl/replay_buffer.h"
#include "rl/td3.h"

// what one training call did, summed over its iterations (the trainer averages for train.csv)
struct HighStats {
    double critic_loss = 0;
    double actor_loss = 0;
    double mean_q = 0;
    int iterations = 0;
    int relabeled_changed = 0;   // relabeled subgoals that differ from the stored one
};

class HighLevel {
public:
    virtual ~HighLevel() = default;

    // subgoal (G) for a decision at input (S + goal_dim) = [state, final goal] as the manager
    // sees them; explore adds the exploration noise (clipped to the subgoal bounds)
    virtual void propose(const float* input, bool explore, Rng* rng, float* subgoal) = 0;

    // iterations manager updates from buffer; controller relabels the stored subgoals
    virtual HighStats train(const HighReplayBuffer& buffer, const Td3& controller, int iterations,
                            Rng* rng) = 0;

    // everything needed to continue bit for bit, under prefix
    virtual void save(TensorFileWriter* writer, const std::string& prefix) const = 0;
    virtual bool load(const TensorFile& file, const std::string& prefix, std::string* error) = 0;
};
