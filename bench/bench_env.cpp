// env_step_<task>: one env step of each task (all physics substeps, observation, reward) with
// uniformly random actions, resetting at episode ends. The extra field physics_us is the median
// time of the bare physics of one env step on the same model and data (physics_steps mj_step
// calls with random controls): median_us minus physics_us is what the wrapper adds.
#include "bench/bench.h"

#include "core/clock.h"
#include "core/rng.h"
#include "env/task.h"

#include <algorithm>
#include <cstdio>
#include <memory>
#include <vector>

namespace {

// median microseconds of the bare physics of one env step, over about budget seconds
double bare_physics_us(Task& task, double budget) {
    const TaskInfo& info = task.info();
    const mjModel* m = task.model();
    mjData* d = task.data();
    Rng rng(2);
    std::vector<double> us;
    task.reset(1, false);
    const double end = now_seconds() + budget;
    for (int step = 0; us.size() < 50 || now_seconds() < end; ++step) {
        if (step == info.episode_length) {
            task.reset(uint64_t(us.size()), false);
            step = 0;
        }
        for (int k = 0; k < m->nu; ++k) d->ctrl[k] = rng.uniform(info.action_low[k], info.action_high[k]);
        const double t0 = now_seconds();
        for (int s = 0; s < info.physics_steps; ++s) mj_step(m, d);
        us.push_back((now_seconds() - t0) * 1e6);
    }
    std::sort(us.begin(), us.end());
    return us[us.size() / 2];
}

// what one env_step benchmark keeps between calls
struct EnvStepState {
    std::unique_ptr<Task> task;
    Rng rng{1};
    std::vector<float> action;   // (action_dim)
    uint64_t episode = 1;
};

Benchmark env_step_bench(const std::string& name) {
    return {"env_step_" + name, [name]() {
                TaskConfig config;
                config.name = name;
                auto state = std::make_shared<EnvStepState>();
                state->task = make_task(config);
                state->action.resize(size_t(state->task->info().action_dim));
                state->task->reset(state->episode, false);

                BenchRun run;
                run.step = [state]() {
                    Task& task = *state->task;
                    const TaskInfo& info = task.info();
                    for (int k = 0; k < info.action_dim; ++k)
                        state->action[k] = state->rng.uniform(info.action_low[k], info.action_high[k]);
                    if (task.step(state->action.data()).done) task.reset(++state->episode, false);
                };
                run.extra = [state]() {
                    char buf[96];
                    std::snprintf(buf, sizeof buf, " physics_us=%.2f physics_steps=%d",
                                  bare_physics_us(*state->task, 0.3), state->task->info().physics_steps);
                    return std::string(buf);
                };
                return run;
            }};
}

}  // namespace

void add_env_benches(std::vector<Benchmark>& out) {
    for (const std::string& name : task_names()) out.push_back(env_step_bench(name));
}
