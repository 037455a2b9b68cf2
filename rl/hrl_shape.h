// The sizes, indices and bounds both levels share, resolved from a task and a run's config.
//
//   HrlShape shape = make_hrl_shape(task->info(), config);   // throws std::runtime_error
//   // controller input: [state with zeroed_index set to 0 | subgoal]  (state_dim + subgoal_dim)
//   // manager input:    [state with manager_zeroed_index set to 0 | final goal]
#pragma once
#include <vector>

#include "env/task.h"
#include "rl/train_config.h"

struct HrlShape {
    int state_dim = 0;                  // S, the task's observation
    int goal_dim = 0;                   // the final goal
    int subgoal_dim = 0;                // G
    int action_dim = 0;                 // A
    int c = 10;                         // manager period
    int episode_length = 0;
    bool relative = true;               // relative subgoals (carried, corrected)
    std::vector<int> goal_index;        // (G) observation indices of the achieved goal
    std::vector<int> zeroed_index;      // observation indices zeroed in the controller input
    std::vector<int> manager_zeroed_index;   // zeroed in the manager input (--image)
    std::vector<float> action_bound;    // (A) symmetric controller action bounds
    std::vector<float> subgoal_bound;   // (G) subgoals lie in [-bound, bound]
    float low_noise = 1.0f;             // exploration sigmas, absolute units
    float high_noise = 1.0f;

    int low_input_dim() const { return state_dim + subgoal_dim; }
    int high_input_dim() const { return state_dim + goal_dim; }
};

// checks the task against what the agent needs (symmetric action bounds, a period dividing the
// episode, achieved goals at the first observation entries for relative subgoals) and resolves
// the config's task-dependent defaults; throws std::runtime_error with a clear message
HrlShape make_hrl_shape(const Task& task, const TrainConfig& config);

// out (n) = in (n) with the given indices set to zero
void copy_zeroed(const float* in, int n, const std::vector<int>& zeroed, float* out);
