// bin/waypoints: runs a trained policy file's controller in a maze task with an oracle high level,
// to tell a controller that cannot walk from a high level that does not lead it.
//   bin/waypoints --policy FILE --env NAME [task options] [--episodes N] [--seed S] [--ahead D]
//                 [--clearance C] [--svg FILE]
// The oracle plans the shortest free path from the start to the evaluation goal (env/map_path.h)
// and, every c steps, gives the controller the subgoal (the path point D further on than the
// agent's nearest) - ag, clipped to the subgoal bounds; between decisions the subgoal carries as
// ag + g - ag', as a trained high level's would. Episodes are evaluation episodes (the task's
// evaluation start and goal, no exploration noise). Bad input: a message and exit code 2.
#include "core/files.h"
#include "core/parse.h"
#include "diffusion/loaded_policy.h"
#include "env/map_path.h"
#include "env/physics.h"
#include "env/svg_map.h"
#include "env/task.h"
#include "env/task_config.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

struct BadInput : std::runtime_error {
    using std::runtime_error::runtime_error;
};

void usage(FILE* f) {
    std::fprintf(f,
                 "usage: waypoints --policy FILE --env NAME [task options] [--episodes N] [--seed S]\n"
                 "                 [--ahead D] [--clearance C] [--svg FILE]\n"
                 "Runs the controller of a policy file (bin/train's DIR/policy.bin or --export-policy) in a\n"
                 "maze task, led by an oracle high level along the shortest free path to the evaluation goal.\n\n"
                 "  --policy FILE    the policy file (required)\n"
                 "  --episodes N     evaluation episodes (default 20)\n"
                 "  --seed S         episode e resets with seed S + e (default 0)\n"
                 "  --ahead D        the subgoal leads the agent by D along the path (default 4)\n"
                 "  --clearance C    the path keeps C from walls (default: a quarter of the cell size)\n"
                 "  --svg FILE       draw the planned path and every episode's trajectory\n"
                 "%s",
                 task_flags_help());
}

struct Options {
    TaskConfig task;
    std::string policy_path, svg_path;
    uint64_t episodes = 20, seed = 0;
    double ahead = 4, clearance = -1;
};

Options parse_options(int argc, char** argv) {
    Options o;
    bool have_env = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        const auto value = [&]() -> std::string {
            if (i + 1 >= argc) throw BadInput(a + " wants a value");
            return argv[++i];
        };
        bool takes_value = false;
        if (a == "--policy") {
            o.policy_path = value();
        } else if (a == "--svg") {
            o.svg_path = value();
        } else if (a == "--episodes" || a == "--seed") {
            const std::string v = value();
            uint64_t* target = a == "--seed" ? &o.seed : &o.episodes;
            if (!parse_uint64(v, target) || (a == "--episodes" && (o.episodes < 1 || o.episodes > 100000)))
                throw BadInput(a + " wants " + (a == "--seed" ? "a non-negative integer" : "an integer in 1..100000") +
                               ", got '" + v + "'");
        } else if (a == "--ahead" || a == "--clearance") {
            const std::string v = value();
            double* target = a == "--ahead" ? &o.ahead : &o.clearance;
            if (!parse_double(v, target) || *target < 0 || (a == "--ahead" && *target <= 0))
                throw BadInput(a + " wants a " + (a == "--ahead" ? "positive" : "non-negative") + " number, got '" +
                               v + "'");
        } else if (a.size() > 2 && a[0] == '-' && a[1] == '-' && is_task_flag(a, &takes_value)) {
            const std::string v = takes_value ? value() : std::string();
            std::string error;
            if (!parse_task_flag(o.task, a, v, &error)) throw BadInput(error);
            have_env |= a == "--env";
        } else {
            throw BadInput("unknown argument '" + a + "' (see --help)");
        }
    }
    if (o.policy_path.empty()) throw BadInput("--policy FILE is required (see --help)");
    if (!have_env) throw BadInput("--env NAME is required (see --help)");
    return o;
}

// the policy file loaded into an owned, max-aligned block
void load_policy(const std::string& path, LoadedPolicy* out) {
    std::string bytes, error;
    if (!read_file(path, &bytes, &error)) throw BadInput(error);
    if (!out->load(bytes.data(), bytes.size(), &error)) throw BadInput(path + ": " + error);
}

struct EpisodeResult {
    bool success = false;
    int success_step = -1;
    double final_distance = 0;
    double travelled = 0;        // sum of ||ag' - ag|| over the steps
    long saturated = 0;          // action components within 1% of their bound
    std::vector<double> trace;   // (T x 2) ag
};

EpisodeResult run_episode(Task& task, HidiPolicy* policy, const Options& o, uint64_t seed, double clearance,
                          std::vector<double>* planned) {
    const TaskInfo& info = task.info();
    const int G = info.goal_dim, A = info.action_dim;
    task.reset(seed, /*eval=*/true);
    const TaskMap map = task.map();
    const double start[2] = {task.achieved_goal()[0], task.achieved_goal()[1]};
    const double goal[2] = {task.desired_goal()[0], task.desired_goal()[1]};
    const std::vector<double> path = shortest_free_path(map, start, goal, clearance, 0.25);
    if (path.empty()) {
        char message[160];
        std::snprintf(message, sizeof message,
                      "no free path from the start to the goal keeps %g from the walls (try a smaller --clearance)",
                      clearance);
        throw BadInput(message);
    }
    if (planned->empty()) *planned = path;
    EpisodeResult r;
    std::vector<float> subgoal(static_cast<size_t>(G)), action(static_cast<size_t>(A));
    size_t along = 0;
    double carrot[2], ag[2] = {start[0], start[1]};
    r.trace = {ag[0], ag[1]};
    for (int t = 0; t < info.episode_length; ++t) {
        if (t % info.manager_period == 0) {
            point_ahead(path, ag, o.ahead, &along, carrot);
            for (int g = 0; g < G; ++g) {
                const float b = info.subgoal_bound[size_t(g)];
                subgoal[size_t(g)] = std::clamp(float(carrot[g] - ag[g]), -b, b);
            }
        }
        hidi_policy_act_low(policy, task.observation(), subgoal.data(), action.data());
        for (int a = 0; a < A; ++a) r.saturated += std::fabs(action[size_t(a)]) >= 0.99f * info.action_high[size_t(a)];
        const StepResult step = task.step(action.data());
        const double next[2] = {task.achieved_goal()[0], task.achieved_goal()[1]};
        for (int g = 0; g < G; ++g) subgoal[size_t(g)] += float(ag[g] - next[g]);
        r.travelled += std::hypot(next[0] - ag[0], next[1] - ag[1]);
        ag[0] = next[0], ag[1] = next[1];
        r.trace.insert(r.trace.end(), {ag[0], ag[1]});
        if (step.success && !r.success) r.success = true, r.success_step = t + 1;
        if (step.done) break;
    }
    r.final_distance = task.goal_distance();
    return r;
}

int run(const Options& o) {
    std::unique_ptr<Task> task;
    try {
        task = make_task(o.task);
    } catch (const std::runtime_error& e) {
        throw BadInput(e.what());
    }
    const TaskInfo& info = task->info();
    if (!info.relative_subgoals || info.goal_dim != 2)
        throw BadInput(info.name + " has no x,y subgoals: waypoints leads controllers in the 2-D maze tasks");
    LoadedPolicy loaded;
    load_policy(o.policy_path, &loaded);
    HidiPolicy* p = loaded.get();
    if (hidi_policy_obs_dim(p) != info.obs_dim || hidi_policy_subgoal_dim(p) != info.goal_dim ||
        hidi_policy_action_dim(p) != info.action_dim)
        throw BadInput(o.policy_path + ": a policy for observation " + std::to_string(hidi_policy_obs_dim(p)) +
                       ", subgoal " + std::to_string(hidi_policy_subgoal_dim(p)) + ", action " +
                       std::to_string(hidi_policy_action_dim(p)) + ", not " + info.name + "'s " +
                       std::to_string(info.obs_dim) + ", " + std::to_string(info.goal_dim) + ", " +
                       std::to_string(info.action_dim));
    const double clearance = o.clearance >= 0 ? o.clearance : default_clearance(task->map());

    std::vector<double> planned;
    std::vector<std::vector<double>> traces;
    int successes = 0;
    double distance = 0, travelled = 0, saturated = 0;
    long steps = 0;
    for (uint64_t e = 0; e < o.episodes; ++e) {
        const EpisodeResult r = run_episode(*task, p, o, o.seed + e, clearance, &planned);
        const long T = long(r.trace.size() / 2) - 1;
        std::printf("episode %llu: %s, final distance %.2f, moved %.3f per step\n", (unsigned long long)e,
                    r.success ? ("success at step " + std::to_string(r.success_step)).c_str() : "no success",
                    r.final_distance, r.travelled / double(std::max(T, 1L)));
        successes += r.success;
        distance += r.final_distance;
        travelled += r.travelled;
        saturated += double(r.saturated);
        steps += T;
        traces.push_back(r.trace);
    }
    double length = 0;
    for (size_t k = 2; k < planned.size(); k += 2)
        length += std::hypot(planned[k] - planned[k - 2], planned[k + 1] - planned[k - 1]);
    const double n = double(o.episodes);
    std::printf("%s, controller of %s led along a %.1f-long path (clearance %.2f, ahead %.2f):\n", info.name.c_str(),
                o.policy_path.c_str(), length, clearance, o.ahead);
    std::printf("  success %d/%llu (%.2f), mean final distance %.2f, moved %.3f per step, %.0f%% of torques saturated\n",
                successes, (unsigned long long)o.episodes, successes / n, distance / n,
                travelled / double(std::max(steps, 1L)),
                100.0 * saturated / (double(std::max(steps, 1L)) * info.action_dim));
    if (!o.svg_path.empty()) {
        traces.insert(traces.begin(), planned);
        write_text_file(o.svg_path, svg_map(task->map(), traces));
        std::printf("  drawn in %s (the planned path first)\n", o.svg_path.c_str());
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    for (int i = 1; i < argc; ++i)
        if (std::string(argv[i]) == "--help" || std::string(argv[i]) == "-h") {
            usage(stdout);
            return 0;
        }
    try {
        return run(parse_options(argc, argv));
    } catch (const BadInput& e) {
        std::fprintf(stderr, "waypoints: %s\n", e.what());
        return 2;
    } catch (const std::runtime_error& e) {
        std::fprintf(stderr, "waypoints: %s\n", e.what());
        return 1;
    }
}
