// No heap allocation per step: after construction, reset / step / save_state / restore_state of
// every task (and the --image and --stochastic variants) make no C++ allocation. This binary
// replaces the global operator new to count them.
#include "env/task.h"
#include "core/rng.h"
#include "tests/alloc_counter.h"
#include "tests/check.h"

#include <cstdio>
#include <cstdlib>
#include <new>
#include <vector>


int main() {
    std::vector<TaskConfig> configs;
    for (const std::string& name : task_names()) {
        TaskConfig c;
        c.name = name;
        configs.push_back(c);
    }
    TaskConfig variant;
    variant.name = "AntPush";
    variant.image = true;
    variant.stochastic_sigma = 0.05;
    configs.push_back(variant);

    for (const TaskConfig& config : configs) {
        std::unique_ptr<Task> task = make_task(config);
        const TaskInfo& info = task->info();
        const int steps = 250;
        std::vector<float> actions(size_t(steps) * info.action_dim);
        Rng rng(4);
        for (int s = 0; s < steps; ++s)
            for (int k = 0; k < info.action_dim; ++k)
                actions[size_t(s) * info.action_dim + k] = rng.uniform(info.action_low[k], info.action_high[k]);
        TaskState state;
        task->save_state(&state);   // sizes the state's buffers once

        const long before = allocation_count();
        task->reset(3, false);
        for (int s = 0; s < steps; ++s) {
            if (task->step(&actions[size_t(s) * info.action_dim]).done) task->reset(uint64_t(s), true);
            if (s == steps / 2) task->save_state(&state);
        }
        task->restore_state(state);
        task->step(&actions[0]);
        if (allocation_count() != before) {
            std::fprintf(stderr, "%s: %ld allocations in reset/step/save/restore\n", info.name.c_str(),
                         allocation_count() - before);
            return 1;
        }
    }
    std::printf("test_env_alloc: ok\n");
    return 0;
}
