// The low level: a goal-conditioned TD3 on [state with x,y zeroed, subgoal], its exploration,
// the relative subgoal transition and the intrinsic reward (spec algorithm.md §1).
//
//   Controller ctrl(shape, config.low, &rng);
//   ctrl.act(obs, subgoal, /*explore=*/true, &rng, action);
//   ctrl.next_subgoal(ag, subgoal, ag_next, next);        // g' = ag + g - ag' (relative)
//   float r = ctrl.intrinsic_reward(ag, subgoal, ag_next, action);
//   Td3Stats sum = ctrl.train(low_buffer, 500, &rng);
#pragma once
#include <vector>

#include "core/rng.h"
#include "rl/hrl_shape.h"
#include "rl/replay_buffer.h"
#include "rl/td3.h"

// a Td3Config for one level of a run
Td3Config level_td3_config(const LevelConfig& level, int input_dim, int action_dim,
                           const std::vector<float>& bound);

// Td3Stats summed over iterations, with their count
struct LowStats {
    double critic_loss = 0, actor_loss = 0, mean_q = 0;
    int iterations = 0;
};

class Controller {
public:
    Controller(const HrlShape& shape, const LevelConfig& level, double intrinsic_scale, Rng* rng);

    // input (S + G) = [obs with the zeroed indices set to 0 | subgoal]
    void make_input(const float* obs, const float* subgoal, float* input) const;
    // action (A) = pi(input) (+ exploration noise, clipped to the bounds)
    void act(const float* obs, const float* subgoal, bool explore, Rng* rng, float* action);

    // next (G): relative subgoals carry as ag + g - ag_next; absolute ones stay
    void next_subgoal(const float* ag, const float* subgoal, const float* ag_next, float* next) const;
    // relative: -scale ||ag + g - ag_next||; absolute: scale 0.1 (-||ag_next - g||^2 - 1e-4 ||a||^2)
    float intrinsic_reward(const float* ag, const float* subgoal, const float* ag_next,
                           const float* action) const;

    LowStats train(const LowReplayBuffer& buffer, int iterations, Rng* rng);

    Td3& td3() { return td3_; }
    const Td3& td3() const { return td3_; }

private:
    HrlShape shape_;
    double intrinsic_scale_;
    int batch_size_;
    Td3 td3_;
    LowBatch batch_;
    std::vector<float> input_;   // (S + G) for act
};
