// Trainer::evaluate's figures recomputed another way: the trainer's policy is exported, loaded
// through the embeddable C API (diffusion/policy.h) and run on a task of its own, reset with the
// same per-episode seeds (eval_episode_seed); from those episodes this test computes the success
// rate, the mean final distance, the reachability and the two subgoal columns of eval.csv
// (subgoal_length: mean ||g|| of the decisions; subgoal_saturated: the fraction of their
// components within 1% of the bound) and compares. Untrained small networks on PointMaze:
// hiro's tanh actor gives small subgoals; hidi's DDPM clamps many sampled components to the
// bound, so its saturated share is strictly between 0 and 1.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "diffusion/loaded_policy.h"
#include "env/task.h"
#include "rl/trainer.h"
#include "tests/check.h"
#include "tests/exported_policy.h"

namespace {

TrainConfig small_config(const std::string& method) {
    TrainConfig c;
    c.task.name = "PointMaze";
    c.method = method;
    c.seed = 21;
    c.eval_episodes = 2;
    c.low.hidden = 16;
    c.high.hidden = 16;
    c.hidi.diffusion_hidden = 16;
    return c;
}

// evaluate's figures from the exported policy on a task of its own
EvalResult recompute(const Trainer& trainer, int64_t index) {
    LoadedPolicy loaded;
    load_exported_policy(trainer, &loaded);
    HidiPolicy* p = loaded.get();

    const HrlShape& shape = trainer.shape();
    const int G = shape.subgoal_dim, c = shape.c;
    std::unique_ptr<Task> task = make_task(trainer.config().task);
    std::vector<float> action(size_t(shape.action_dim)), target(G);
    EvalResult out;
    double reach = 0, length = 0;
    long reach_n = 0, decisions = 0, saturated = 0;
    const int episodes = trainer.config().eval_episodes;
    for (int e = 0; e < episodes; ++e) {
        const uint64_t seed = eval_episode_seed(trainer.config().seed, index, e);
        task->reset(seed, /*eval=*/true);
        hidi_policy_reset(p, seed);
        bool success = false;
        for (int t = 0;; ++t) {
            const bool decision = t % c == 0;
            std::vector<double> ag(task->achieved_goal(), task->achieved_goal() + G);
            hidi_policy_act(p, task->observation(), task->desired_goal(), action.data());
            if (decision) {   // the subgoal this act proposed
                const float* g = hidi_policy_subgoal(p);
                double norm2 = 0;
                for (int d = 0; d < G; ++d) {
                    norm2 += double(g[d]) * g[d];
                    saturated += std::fabs(g[d]) >= 0.99f * shape.subgoal_bound[size_t(d)];
                    target[size_t(d)] = shape.relative ? float(ag[size_t(d)]) + g[d] : g[d];
                }
                length += std::sqrt(norm2);
                ++decisions;
            }
            const StepResult r = task->step(action.data());
            success |= r.success;
            if ((t + 1) % c == 0) {
                double d2 = 0;
                for (int d = 0; d < G; ++d) {
                    const double diff = double(target[size_t(d)]) - task->achieved_goal()[d];
                    d2 += diff * diff;
                }
                reach += std::sqrt(d2);
                ++reach_n;
            }
            if (r.done) break;
        }
        out.success_rate += success ? 1.0 / episodes : 0.0;
        out.mean_final_distance += task->goal_distance() / episodes;
    }
    out.reachability = reach / double(reach_n);
    out.subgoal_length = length / double(decisions);
    out.subgoal_saturated = double(saturated) / double(decisions * G);
    return out;
}

// evaluate(index) against the recomputation; returns the saturated share
double check_method(const std::string& method, int64_t index) {
    Trainer trainer(small_config(method));
    const EvalResult got = trainer.evaluate(index);
    const EvalResult want = recompute(trainer, index);
    std::printf("%s: success %.2f, final distance %.4f, reachability %.4f, subgoal length %.4f, at the bound %.4f\n",
                method.c_str(), got.success_rate, got.mean_final_distance, got.reachability, got.subgoal_length,
                got.subgoal_saturated);
    CHECK_NEAR(got.success_rate, want.success_rate, 1e-12);
    CHECK_NEAR(got.mean_final_distance, want.mean_final_distance, 1e-9);
    CHECK_NEAR(got.reachability, want.reachability, 1e-5);
    CHECK_NEAR(got.subgoal_length, want.subgoal_length, 1e-9);
    CHECK_NEAR(got.subgoal_saturated, want.subgoal_saturated, 1e-12);
    CHECK(got.subgoal_length > 0);
    return got.subgoal_saturated;
}

}  // namespace

int main() {
    CHECK(check_method("hiro", 3) < 0.01);   // an untrained tanh actor stays near 0
    const double hidi = check_method("hidi", 5);
    CHECK(hidi > 0.05 && hidi < 0.95);       // clamped DDPM samples: some at the bound, not all
    std::printf("evaluation figures ok\n");
    return 0;
}
