#include "rl/hrl_shape.h"

#include <stdexcept>
#include <string>

HrlShape make_hrl_shape(const Task& task, const TrainConfig& config) {
    const TaskInfo& info = task.info();
    HrlShape s;
    s.state_dim = info.obs_dim;
    s.goal_dim = info.goal_dim;
    s.subgoal_dim = info.goal_dim;
    s.action_dim = info.action_dim;
    s.c = config.manager_period > 0 ? config.manager_period : info.manager_period;
    s.episode_length = info.episode_length;
    s.relative = info.relative_subgoals;
    if (s.episode_length % s.c != 0 || (info.early_stop && 10 % s.c != 0))
        throw std::runtime_error("--manager-period " + std::to_string(s.c) + " must divide the episode length (" +
                                 std::to_string(s.episode_length) + ")" +
                                 (info.early_stop ? " and 10 (the early stop's period)" : ""));
    for (int a = 0; a < s.action_dim; ++a) {
        if (info.action_low[size_t(a)] != -info.action_high[size_t(a)])
            throw std::runtime_error(info.name + ": action bounds are not symmetric");
        s.action_bound.push_back(info.action_high[size_t(a)]);
    }
    for (int g = 0; g < s.subgoal_dim; ++g)
        s.subgoal_bound.push_back(float(info.subgoal_bound[size_t(g)] * config.subgoal_bound_scale));
    if (s.relative) {
        // relative subgoals move the achieved goal, which is the first entries of the state
        const float* obs = task.observation();
        const float* ag = task.achieved_goal();
        for (int g = 0; g < s.goal_dim; ++g) {
            if (obs[g] != ag[g])
                throw std::runtime_error(info.name + ": achieved goal is not the first observation entries");
            s.goal_index.push_back(g);
        }
    }
    for (int k = 0; k < 2; ++k) {
        const int i = info.xy_index[k];
        if (i < 0) continue;
        if (s.relative || info.zero_xy_everywhere) s.zeroed_index.push_back(i);
        if (info.zero_xy_everywhere) s.manager_zeroed_index.push_back(i);
    }
    // spec algorithm.md §1: sigma 1.0 at both levels in mazes, 0.1 (low) / 0.2 (high) for the arm
    const double low = config.low.expl_noise >= 0 ? config.low.expl_noise : (s.relative ? 1.0 : 0.1);
    const double high = config.high.expl_noise >= 0 ? config.high.expl_noise : (s.relative ? 1.0 : 0.2);
    s.low_noise = float(low);
    s.high_noise = float(high);
    return s;
}

void copy_zeroed(const float* in, int n, const std::vector<int>& zeroed, float* out) {
    for (int i = 0; i < n; ++i) out[i] = in[i];
    for (int i : zeroed) out[i] = 0.0f;
}
