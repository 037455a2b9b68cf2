// The embeddable policy (diffusion/policy.h) loaded from a Trainer's export (rl/policy_export.h)
// acts bit for bit as the full build's evaluation-mode acting (Trainer::evaluate's rule: no
// noise, proposals every c steps, relative subgoals carried as ag + g - ag') for the same seed
// and inputs: the policy runs the same network, sampler and GP code on the same draws of
// Rng(seed, 1). Covered: hiro (TD3 high level), hidi with and without a fitted GP at epsilon 0.5
// (GP means and diffusion samples both occur), hidi-eps (uniform selection) and hidi on
// Reacher3D (absolute subgoals). Reset and act allocate nothing, from the first call on a
// thread that has run nothing else. Untrained networks (training does not change the acting
// code paths).
//
// The committed file of tests/embed_policy_act.cpp comes from
//   bin/tests/test_policy_export --write-golden tests/data/policy_golden.bin
// (a PointMaze hidi policy plus "golden/..." entries: seed, inputs and the actions expected).
#include <algorithm>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "core/rng.h"
#include "diffusion/loaded_policy.h"
#include "rl/hidi_manager.h"
#include "rl/policy_export.h"
#include "rl/trainer.h"
#include "tests/alloc_counter.h"
#include "tests/check.h"
#include "tests/exported_policy.h"

namespace {

constexpr int kSteps = 60;   // six decisions at PointMaze's c = 10

TrainConfig small_config(const std::string& method, const std::string& task = "PointMaze") {
    TrainConfig c;
    c.task.name = task;
    c.method = method;
    c.seed = 7;
    c.low.hidden = 16;
    c.low.buffer = 1000;
    c.high.hidden = 16;
    c.high.batch = 8;
    c.high.buffer = 100;
    c.hidi.diffusion_hidden = 16;
    c.hidi.gp_inducing = 8;
    c.hidi.gp_data = 64;
    c.hidi.epsilon = 0.5;
    return c;
}

// fits the hidi manager's GP on random pairs (the trainer has no GP until it has trained)
void fit_gp(Trainer* trainer) {
    auto* manager = dynamic_cast<HidiManager*>(&trainer->high_level());
    CHECK(manager != nullptr);
    const HrlShape& shape = trainer->shape();
    const int in = shape.high_input_dim(), G = shape.subgoal_dim, B = 8;
    Rng rng(99);
    std::vector<float> x(size_t(B) * in), g(size_t(B) * G);
    for (int batch = 0; batch < 4; ++batch) {
        for (float& v : x) v = rng.uniform(-4.0f, 4.0f);
        for (size_t k = 0; k < g.size(); ++k) g[k] = 0.5f * x[k % size_t(in)] + 0.1f * rng.normal();
        manager->add_gp_pairs(x.data(), g.data(), B);
    }
    CHECK(manager->refit_gp(&rng));
}

// inputs of one episode: obs (kSteps x S) a random walk, goal (goal_dim)
void make_inputs(const HrlShape& shape, uint64_t seed, std::vector<float>* obs, std::vector<float>* goal) {
    Rng rng(seed);
    const int S = shape.state_dim;
    obs->assign(size_t(kSteps) * S, 0.0f);
    for (int s = 0; s < S; ++s) (*obs)[size_t(s)] = rng.uniform(-1.0f, 1.0f);
    for (int t = 1; t < kSteps; ++t)
        for (int s = 0; s < S; ++s)
            (*obs)[size_t(t) * S + s] = (*obs)[size_t(t - 1) * S + s] + 0.3f * rng.normal();
    goal->assign(size_t(shape.goal_dim), 0.0f);
    for (float& v : *goal) v = rng.uniform(-2.0f, 8.0f);
}

// actions (kSteps x A) of the full build's evaluation-mode acting, as Trainer::evaluate does it
std::vector<float> reference_actions(Trainer* trainer, uint64_t seed, const std::vector<float>& obs,
                                     const std::vector<float>& goal) {
    const HrlShape& shape = trainer->shape();
    const int S = shape.state_dim, G = shape.subgoal_dim, A = shape.action_dim;
    Controller& controller = trainer->controller();
    HighLevel& manager = trainer->high_level();
    Rng policy_rng(seed, 1), unused(0);
    std::vector<float> high_in(size_t(shape.high_input_dim())), subgoal(G), next(G), ag(G), ag_next(G);
    std::vector<float> actions(size_t(kSteps) * A);
    const auto propose = [&](const float* o) {
        copy_zeroed(o, S, shape.manager_zeroed_index, high_in.data());
        std::copy(goal.begin(), goal.end(), high_in.begin() + S);
        manager.propose(high_in.data(), /*explore=*/false, &policy_rng, subgoal.data());
    };
    propose(obs.data());
    for (int t = 0; t < kSteps; ++t) {
        const float* o = obs.data() + size_t(t) * S;
        controller.act(o, subgoal.data(), /*explore=*/false, &unused, actions.data() + size_t(t) * A);
        if (t + 1 == kSteps) break;
        const float* o_next = o + S;
        if (shape.relative)
            for (int g = 0; g < G; ++g) ag[g] = o[shape.goal_index[g]], ag_next[g] = o_next[shape.goal_index[g]];
        controller.next_subgoal(ag.data(), subgoal.data(), ag_next.data(), next.data());
        std::swap(subgoal, next);
        if ((t + 1) % shape.c == 0) propose(o_next);
    }
    return actions;
}

// with a fitted GP at epsilon 0.5, the episode's decisions include both GP means (the policy's
// subgoal equals the clamped predictive mean) and actor subgoals (it does not)
void check_both_rules(Trainer* trainer, HidiPolicy* p, uint64_t seed, const std::vector<float>& obs,
                      const std::vector<float>& goal) {
    const HrlShape& shape = trainer->shape();
    const int S = shape.state_dim, G = shape.subgoal_dim, in = shape.high_input_dim();
    SparseGp* gp = dynamic_cast<HidiManager&>(trainer->high_level()).gp();
    std::vector<float> action(static_cast<size_t>(shape.action_dim)), x(static_cast<size_t>(in));
    std::vector<double> xd(static_cast<size_t>(in)), mean(static_cast<size_t>(G));
    int gp_means = 0, decisions = 0;
    hidi_policy_reset(p, seed);
    for (int t = 0; t < kSteps; ++t) {
        const float* o = obs.data() + size_t(t) * S;
        hidi_policy_act(p, o, goal.data(), action.data());
        if (t % shape.c != 0) continue;
        copy_zeroed(o, S, shape.manager_zeroed_index, x.data());
        std::copy(goal.begin(), goal.end(), x.begin() + S);
        for (int k = 0; k < in; ++k) xd[size_t(k)] = x[size_t(k)];
        double var = 0;
        gp->predict(xd.data(), 1, mean.data(), &var, /*with_noise=*/true);
        bool same = true;
        for (int d = 0; d < G; ++d) {
            const float b = shape.subgoal_bound[size_t(d)];
            same &= hidi_policy_subgoal(p)[d] == std::min(b, std::max(-b, float(mean[size_t(d)])));
        }
        gp_means += same ? 1 : 0;
        ++decisions;
    }
    CHECK(gp_means > 0 && gp_means < decisions);
}

// hidi_policy_act_low with subgoals of its own equals the full build's controller, allocates
// nothing, and leaves the episode's acting as it was
void check_controller_alone(Trainer* trainer, HidiPolicy* p) {
    const HrlShape& shape = trainer->shape();
    const int S = shape.state_dim, G = shape.subgoal_dim, A = shape.action_dim;
    std::vector<float> obs, goal, subgoal(static_cast<size_t>(G)), got(static_cast<size_t>(A)), expected(static_cast<size_t>(A));
    make_inputs(shape, 9, &obs, &goal);
    Rng rng(4), unused(0);
    hidi_policy_reset(p, 11);
    std::vector<float> plain(static_cast<size_t>(A)), mixed(static_cast<size_t>(A));
    for (int t = 0; t < kSteps; ++t) {
        const float* o = obs.data() + size_t(t) * S;
        for (int g = 0; g < G; ++g) subgoal[size_t(g)] = rng.uniform(-1.0f, 1.0f) * shape.subgoal_bound[size_t(g)];
        const long allocations = allocation_count();
        hidi_policy_act_low(p, o, subgoal.data(), got.data());
        CHECK(allocation_count() == allocations);
        trainer->controller().act(o, subgoal.data(), /*explore=*/false, &unused, expected.data());
        for (int a = 0; a < A; ++a) CHECK(got[size_t(a)] == expected[size_t(a)]);
        hidi_policy_act(p, o, goal.data(), mixed.data());
    }
    // the same episode without the interleaved controller calls acts the same
    hidi_policy_reset(p, 11);
    for (int t = 0; t < kSteps; ++t) {
        hidi_policy_act(p, obs.data() + size_t(t) * S, goal.data(), plain.data());
        if (t + 1 == kSteps) CHECK(plain == mixed);
    }
}

// the policy's actions over the same inputs equal the reference bit for bit, for two seeds
void check_same_actions(const std::string& method, const std::string& task, bool with_gp) {
    TrainConfig config = small_config(method, task);
    Trainer trainer(config);
    if (with_gp) fit_gp(&trainer);
    LoadedPolicy loaded;
    load_exported_policy(trainer, &loaded);
    const HrlShape& shape = trainer.shape();
    HidiPolicy* p = loaded.get();
    CHECK(hidi_policy_obs_dim(p) == shape.state_dim);
    CHECK(hidi_policy_goal_dim(p) == shape.goal_dim);
    CHECK(hidi_policy_subgoal_dim(p) == shape.subgoal_dim);
    CHECK(hidi_policy_action_dim(p) == shape.action_dim);
    const int S = shape.state_dim, A = shape.action_dim;
    // a fresh thread's first reset and acts allocate nothing (no per-thread buffer to grow)
    {
        std::vector<float> obs, goal, action(static_cast<size_t>(A));
        make_inputs(shape, 3, &obs, &goal);
        long allocations = -1;
        std::thread fresh([&] {
            const long before = allocation_count();
            hidi_policy_reset(p, 1);
            for (int t = 0; t < kSteps; ++t) hidi_policy_act(p, obs.data() + size_t(t) * S, goal.data(), action.data());
            allocations = allocation_count() - before;
        });
        fresh.join();
        CHECK(allocations == 0);
    }
    int differing_seeds = 0;
    std::vector<float> first;
    for (uint64_t seed : {11ULL, 12ULL}) {
        std::vector<float> obs, goal;
        make_inputs(shape, 5, &obs, &goal);
        const std::vector<float> expected = reference_actions(&trainer, seed, obs, goal);
        std::vector<float> got(size_t(kSteps) * A);
        // reset and act allocate nothing
        const long allocations = allocation_count();
        hidi_policy_reset(p, seed);
        for (int t = 0; t < kSteps; ++t)
            hidi_policy_act(p, obs.data() + size_t(t) * S, goal.data(), got.data() + size_t(t) * A);
        CHECK(allocation_count() == allocations);
        for (size_t k = 0; k < got.size(); ++k) CHECK(got[k] == expected[k]);
        if (with_gp) check_both_rules(&trainer, p, seed, obs, goal);
        if (!first.empty() && first != got) ++differing_seeds;
        first = got;
    }
    // the sampled high levels draw from the seed's stream: another seed acts differently
    if (method != "hiro") CHECK(differing_seeds == 1);
    check_controller_alone(&trainer, p);
    std::printf("%s on %s (%s subgoals%s): %d actions identical to the full build for 2 seeds\n",
                method.c_str(), task.c_str(), shape.relative ? "relative" : "absolute",
                with_gp ? ", fitted GP" : "", kSteps);
}

// bin/tests/test_policy_export --write-golden FILE: a small hidi policy with its expected actions
int write_golden(const std::string& path) {
    TrainConfig config = small_config("hidi");
    Trainer trainer(config);
    fit_gp(&trainer);
    std::vector<float> obs, goal;
    make_inputs(trainer.shape(), 5, &obs, &goal);
    const uint64_t seed = 11;
    const std::vector<float> actions = reference_actions(&trainer, seed, obs, goal);
    TensorFileWriter writer;
    write_policy(trainer, &writer);
    const int64_t golden_seed = int64_t(seed);
    const HrlShape& shape = trainer.shape();
    writer.add_i64("golden/seed", &golden_seed, {1});
    writer.add_f32("golden/obs", obs.data(), {uint64_t(kSteps), uint64_t(shape.state_dim)});
    writer.add_f32("golden/goal", goal.data(), {uint64_t(shape.goal_dim)});
    writer.add_f32("golden/actions", actions.data(), {uint64_t(kSteps), uint64_t(shape.action_dim)});
    std::string error;
    if (!writer.write(path, &error)) {
        std::fprintf(stderr, "%s\n", error.c_str());
        return 1;
    }
    std::printf("wrote %s\n", path.c_str());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc == 3 && std::string(argv[1]) == "--write-golden") return write_golden(argv[2]);
    check_same_actions("hiro", "PointMaze", false);
    check_same_actions("hidi", "PointMaze", false);
    check_same_actions("hidi", "PointMaze", true);
    check_same_actions("hidi-eps", "PointMaze", false);
    check_same_actions("hidi", "Reacher3D", true);
    return 0;
}
