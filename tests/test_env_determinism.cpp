// Determinism: same seed and actions give identical observations, goals and rewards (bit for
// bit) for every task; save_state / restore_state mid-episode replays the rest exactly, also in a
// fresh task and through the byte form; an exported model reloads into the same trajectory.
#include "env/physics.h"
#include "env/task.h"
#include "core/rng.h"
#include "tests/check.h"

#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

// everything a step hands out, as bytes
struct Trace {
    std::vector<uint8_t> bytes;

    void record(const Task& t, const StepResult& r) {
        const TaskInfo& info = t.info();
        append(t.observation(), sizeof(float) * info.obs_dim);
        append(t.achieved_goal(), sizeof(float) * info.goal_dim);
        append(t.desired_goal(), sizeof(float) * info.goal_dim);
        append(&r.reward, sizeof r.reward);
        const uint8_t flags[2] = {uint8_t(r.done), uint8_t(r.success)};
        append(flags, 2);
    }
    void append(const void* p, size_t n) {
        const uint8_t* b = static_cast<const uint8_t*>(p);
        bytes.insert(bytes.end(), b, b + n);
    }
};

// the actions of one run: uniform in the bounds from a fixed stream
std::vector<float> action_sequence(const TaskInfo& info, int steps, uint64_t seed) {
    Rng rng(seed);
    std::vector<float> a(size_t(info.action_dim) * steps);
    for (int s = 0; s < steps; ++s)
        for (int k = 0; k < info.action_dim; ++k)
            a[size_t(s) * info.action_dim + k] = rng.uniform(info.action_low[k], info.action_high[k]);
    return a;
}

// steps [from, to) of the actions, resetting with seed + 1 when an episode ends
Trace run(Task& t, const std::vector<float>& actions, int from, int to, uint64_t seed) {
    Trace trace;
    for (int s = from; s < to; ++s) {
        const StepResult r = t.step(&actions[size_t(s) * t.info().action_dim]);
        trace.record(t, r);
        if (r.done) t.reset(seed + 1, false);
    }
    return trace;
}

TaskConfig config_of(const std::string& name, double sigma, bool image) {
    TaskConfig c;
    c.name = name;
    c.stochastic_sigma = sigma;
    c.image = image;
    return c;
}

}  // namespace

int main() {
    std::vector<TaskConfig> configs;
    for (const std::string& name : task_names()) configs.push_back(config_of(name, 0, false));
    configs.push_back(config_of("AntMaze", 0.05, true));
    configs.push_back(config_of("AntFall", 0.05, false));
    configs.push_back(config_of("PointMaze", 0.3, true));

    for (const TaskConfig& config : configs) {
        const int steps =
            config.name == "Reacher3D" || config.name == "Pusher" ? 150 : 120;   // crosses an arm episode end
        const int middle = 45;
        const uint64_t seed = 17;
        std::unique_ptr<Task> a = make_task(config), b = make_task(config);
        const std::vector<float> actions = action_sequence(a->info(), steps, 99);

        // two tasks, same seed, same actions
        a->reset(seed, false);
        b->reset(seed, false);
        const Trace ta = run(*a, actions, 0, steps, seed), tb = run(*b, actions, 0, steps, seed);
        CHECK(ta.bytes == tb.bytes);

        // another seed gives another episode
        b->reset(seed + 100, false);
        CHECK(run(*b, actions, 0, steps, seed + 100).bytes != ta.bytes);

        // save mid-episode, run on, restore, replay: the same bits
        a->reset(seed, false);
        const Trace first = run(*a, actions, 0, middle, seed);
        TaskState state;
        a->save_state(&state);
        const Trace rest = run(*a, actions, middle, steps, seed);
        CHECK(first.bytes.size() + rest.bytes.size() == ta.bytes.size());
        CHECK(std::memcmp(rest.bytes.data(), ta.bytes.data() + first.bytes.size(), rest.bytes.size()) == 0);
        a->restore_state(state);
        CHECK(run(*a, actions, middle, steps, seed).bytes == rest.bytes);

        // restore into a fresh task through bytes
        const std::vector<uint8_t> bytes = task_state_to_bytes(state);
        TaskState parsed;
        std::string error;
        CHECK(task_state_from_bytes(bytes.data(), bytes.size(), &parsed, &error));
        std::unique_ptr<Task> c = make_task(config);
        c->restore_state(parsed);
        CHECK(c->step_index() == middle);
        CHECK(run(*c, actions, middle, steps, seed).bytes == rest.bytes);
        CHECK(!task_state_from_bytes(bytes.data(), bytes.size() - 1, &parsed, &error));
        CHECK(!task_state_from_bytes(bytes.data() + 1, bytes.size() - 1, &parsed, &error));

        // the exported MJCF, compiled again, gives the same trajectory
        const std::string path = "/tmp/hidi_test_env_determinism_" + config.name + ".xml";
        a->export_xml(path);
        TaskConfig from_file = config;
        from_file.xml_path = path;
        std::unique_ptr<Task> d = make_task(from_file);
        d->reset(seed, false);
        CHECK(run(*d, actions, 0, steps, seed).bytes == ta.bytes);
        std::remove(path.c_str());
    }

    // a state from another model does not fit
    {
        std::unique_ptr<Task> ant = make_task(config_of("AntMaze", 0, false));
        std::unique_ptr<Task> point = make_task(config_of("PointMaze", 0, false));
        TaskState s;
        ant->save_state(&s);
        bool threw = false;
        try {
            point->restore_state(s);
        } catch (const std::runtime_error& e) {
            threw = std::string(e.what()).find("does not fit") != std::string::npos;
        }
        CHECK(threw);
    }
    std::printf("test_env_determinism: ok\n");
    return 0;
}
