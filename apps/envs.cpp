// bin/envs: lists the tasks, exports a task's MJCF, draws a task's top-down SVG.
//   bin/envs --list
//   bin/envs --env NAME [task options] [--info] [--export-xml FILE] [--svg FILE [--rollout-steps N] [--seed S]]
// Bad input prints a message and exits with code 2.
#include "core/rng.h"
#include "env/physics.h"
#include "env/svg_map.h"
#include "env/task.h"
#include "env/task_config.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

void usage(FILE* f) {
    std::fprintf(f,
                 "usage: envs --list\n"
                 "       envs --env NAME [task options] [--info] [--export-xml FILE]\n"
                 "            [--svg FILE [--rollout-steps N] [--seed S]]\n"
                 "  --list             every task with its observation, action and goal sizes and bounds\n"
                 "  --info             the configured task's sizes and bounds (the default action)\n"
                 "  --export-xml FILE  write the task's MJCF (open it with mujoco-simulate FILE)\n"
                 "  --svg FILE         write a top-down picture of the task\n"
                 "  --rollout-steps N  also draw N steps of uniformly random actions (default 0)\n"
                 "  --seed S           seed of the episode and of the random actions (default 0)\n"
                 "%s",
                 task_flags_help());
}

// "[lo,hi]^n" when every dimension has the same bounds, else "[lo,hi]x[lo,hi]..."
std::string bounds_text(const std::vector<float>& lo, const std::vector<float>& hi) {
    bool same = true;
    for (size_t k = 1; k < lo.size(); ++k) same &= lo[k] == lo[0] && hi[k] == hi[0];
    char buf[64];
    std::string out;
    for (size_t k = 0; k < (same ? 1 : lo.size()); ++k) {
        std::snprintf(buf, sizeof buf, "%s[%.3g,%.3g]", k ? "x" : "", lo[k], hi[k]);
        out += buf;
    }
    if (same && lo.size() > 1) out += "^" + std::to_string(lo.size());
    return out;
}

std::string subgoal_text(const TaskInfo& info) {
    std::vector<float> lo(info.subgoal_bound.size());
    for (size_t k = 0; k < lo.size(); ++k) lo[k] = -info.subgoal_bound[k];
    return bounds_text(lo, info.subgoal_bound) + (info.relative_subgoals ? " relative" : " absolute");
}

void print_table_header() {
    std::printf("%-13s %4s %4s %4s %3s %7s %7s %-6s  %-20s %-38s %s\n", "task", "obs", "act", "goal", "c", "episode",
                "success", "reward", "action bounds", "subgoal bounds", "goal bounds");
}

void print_table_row(const TaskInfo& info) {
    std::printf("%-13s %4d %4d %4d %3d %7d %7g %-6s  %-20s %-38s %s\n", info.name.c_str(), info.obs_dim,
                info.action_dim, info.goal_dim, info.manager_period, info.episode_length, info.success_threshold,
                info.reward == RewardMode::dense ? "dense" : "sparse",
                bounds_text(info.action_low, info.action_high).c_str(), subgoal_text(info).c_str(),
                bounds_text(info.goal_low, info.goal_high).c_str());
}

void print_info(const TaskInfo& info) {
    std::printf("%s: %s\n", info.name.c_str(), info.description.c_str());
    std::printf("  observation %d", info.obs_dim);
    if (info.xy_index[0] >= 0) std::printf(" (x,y at %d,%d)", info.xy_index[0], info.xy_index[1]);
    if (info.image_offset >= 0) std::printf(" (top-down view at %d..%d)", info.image_offset, info.image_offset + 74);
    std::printf("\n  action %d in %s\n", info.action_dim, bounds_text(info.action_low, info.action_high).c_str());
    std::printf("  goal %d in %s\n", info.goal_dim, bounds_text(info.goal_low, info.goal_high).c_str());
    std::printf("  subgoals %s, every c=%d steps%s\n", subgoal_text(info).c_str(), info.manager_period,
                info.zero_xy_everywhere ? ", x,y zeroed in every network input" : "");
    std::printf("  episode %d steps (%d physics steps each)%s; success: distance <= %g\n", info.episode_length,
                info.physics_steps, info.early_stop ? ", early stop after success" : "", info.success_threshold);
    std::printf("  reward %s", info.reward == RewardMode::dense ? "dense (-distance)" : "sparse (-1 until success)");
    if (info.control_cost > 0) std::printf(" - %g ||a||^2", info.control_cost);
    if (info.stochastic_sigma > 0) std::printf("; x,y noise sigma %g per step", info.stochastic_sigma);
    std::printf("\n");
}

bool parse_count(const char* text, long max, long* out) {
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(text, &end, 10);
    if (*text == '\0' || *end != '\0' || errno != 0 || v < 0 || v > max) return false;
    *out = v;
    return true;
}

// random-action episodes from seed, each a trajectory of the map's trace dims, until steps run out
std::vector<std::vector<double>> random_rollouts(Task& task, long steps, uint64_t seed) {
    const TaskInfo& info = task.info();
    const TaskMap map = task.map();
    Rng rng(seed, 1);
    std::vector<float> action(size_t(info.action_dim));
    std::vector<std::vector<double>> paths;
    uint64_t episode = 0;
    while (steps > 0) {
        task.reset(seed + episode++, false);
        std::vector<double> path = {task.achieved_goal()[map.trace_dims[0]], task.achieved_goal()[map.trace_dims[1]]};
        bool done = false;
        while (!done && steps > 0) {
            for (int k = 0; k < info.action_dim; ++k) action[k] = rng.uniform(info.action_low[k], info.action_high[k]);
            done = task.step(action.data()).done;
            --steps;
            path.push_back(task.achieved_goal()[map.trace_dims[0]]);
            path.push_back(task.achieved_goal()[map.trace_dims[1]]);
        }
        paths.push_back(std::move(path));
    }
    return paths;
}

int fail(const std::string& message) {
    std::fprintf(stderr, "envs: %s\n", message.c_str());
    return 2;
}

}  // namespace

int main(int argc, char** argv) {
    TaskConfig config;
    bool list = false, info = false, have_env = false;
    std::string xml_out, svg_out;
    long rollout_steps = 0, seed = 0;

    // arguments
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        const bool has_next = i + 1 < argc;
        bool takes_value = false;
        if (a == "--help" || a == "-h") {
            usage(stdout);
            return 0;
        } else if (a == "--list") {
            list = true;
        } else if (a == "--info") {
            info = true;
        } else if (a == "--export-xml" || a == "--svg") {
            if (!has_next) return fail(a + " wants a file name");
            (a == "--svg" ? svg_out : xml_out) = argv[++i];
        } else if (a == "--rollout-steps" || a == "--seed") {
            if (!has_next) return fail(a + " wants a value");
            long* target = a == "--seed" ? &seed : &rollout_steps;
            if (!parse_count(argv[++i], a == "--seed" ? 1000000000L : 10000000L, target))
                return fail(a + " wants a non-negative integer, got '" + argv[i] + "'");
        } else if (a.size() > 2 && a[0] == '-' && a[1] == '-' && is_task_flag(a, &takes_value)) {
            std::string value;
            if (takes_value) {
                if (!has_next) return fail(a + " wants a value");
                value = argv[++i];
            }
            std::string error;
            if (!parse_task_flag(config, a, value, &error)) return fail(error);
            have_env |= a == "--env";
        } else {
            std::fprintf(stderr, "envs: unknown argument '%s'\n", a.c_str());
            usage(stderr);
            return 2;
        }
    }
    if (!list && !have_env) {
        usage(stderr);
        return 2;
    }
    if (rollout_steps > 0 && svg_out.empty()) return fail("--rollout-steps draws into --svg FILE: give one");

    try {
        // every task, default variant
        if (list) {
            print_table_header();
            for (const std::string& name : task_names()) {
                TaskConfig c;
                c.name = name;
                print_table_row(make_task(c)->info());
            }
        }
        if (!have_env) return 0;

        // the configured task
        std::unique_ptr<Task> task = make_task(config);
        task->reset(uint64_t(seed), false);
        if (info || (xml_out.empty() && svg_out.empty())) print_info(task->info());
        if (!xml_out.empty()) task->export_xml(xml_out);
        if (!svg_out.empty()) {
            const TaskMap map = task->map();
            const std::vector<std::vector<double>> paths =
                rollout_steps > 0 ? random_rollouts(*task, rollout_steps, uint64_t(seed))
                                  : std::vector<std::vector<double>>();
            write_text_file(svg_out, svg_map(map, paths));
        }
    } catch (const std::runtime_error& e) {
        return fail(e.what());
    }
    return 0;
}
