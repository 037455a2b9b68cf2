// rl benchmarks for bin/bench (spec bench.md): one low-level TD3 iteration, the HIRO
// off-policy correction of one manager batch, and one HIDI diffusion actor iteration.
#include <memory>
#include <vector>

#include "bench/bench.h"
#include "core/gemm.h"
#include "core/rng.h"
#include "rl/hidi_manager.h"
#include "rl/hiro_correction.h"
#include "rl/td3.h"

namespace {

constexpr int kState = 30, kGoal = 2, kAction = 8, kHidden = 300, kBatch = 128;

// multiply-adds of one row through a kHidden-kHidden network in -> out
double forward_macs(int in, int out) {
    return double(in) * kHidden + double(kHidden) * kHidden + double(kHidden) * out;
}

// the low-level controller: state 30 + goal 2 -> action 8, bound 30
Td3Config controller_config() {
    Td3Config cfg;
    cfg.input_dim = kState + kGoal;
    cfg.action_dim = kAction;
    cfg.action_bound.assign(kAction, 30.0f);
    cfg.hidden = kHidden;
    cfg.gamma = 0.95f;
    cfg.max_batch = kBatch;
    return cfg;
}

struct Td3Bench {
    Rng rng{1};
    Td3 td3;
    std::vector<float> x, a, r, x2, done;   // (B x 32), (B x 8), (B), (B x 32), (B)
};

// Multiply-adds per row: target actor forward; both target critics forward; both critics
// forward and backward (dW of every layer, dx of all but the first); actor forward; Q1 forward
// and its input gradient (dx of every layer); actor backward (dW of every layer, dx of all but
// the first).
BenchRun td3_update_b128_h300() {
    auto b = std::make_shared<Td3Bench>();
    b->td3 = Td3(controller_config(), &b->rng);
    const int in = kState + kGoal;
    for (int i = 0; i < kBatch * in; ++i) b->x.push_back(b->rng.uniform(-1.0f, 1.0f));
    for (int i = 0; i < kBatch * kAction; ++i) b->a.push_back(b->rng.uniform(-30.0f, 30.0f));
    for (int i = 0; i < kBatch; ++i) b->r.push_back(b->rng.uniform(-3.0f, 0.0f));
    for (int i = 0; i < kBatch * in; ++i) b->x2.push_back(b->rng.uniform(-1.0f, 1.0f));
    for (int i = 0; i < kBatch; ++i) b->done.push_back(i % 10 == 9 ? 1.0f : 0.0f);

    BenchRun run;
    run.step = [b]() {
        const TransitionBatch batch{b->x.data(), b->a.data(), b->r.data(), b->x2.data(),
                                    b->done.data(), kBatch};
        b->td3.update(batch, &b->rng);
    };
    const double actor = forward_macs(in, kAction), critic = forward_macs(in + kAction, 1);
    const double critic_dx = double(kHidden) * kHidden + kHidden;         // dx below layers 2, 3
    const double actor_dx = double(kHidden) * kHidden + double(kHidden) * kAction;
    const double per_row = actor + 2 * critic + 2 * (2 * critic + critic_dx) + actor + 2 * critic +
                           (actor + actor_dx);
    run.flops = 2.0 * kBatch * per_row;
    run.extra = []() { return std::string(" kernel=") + gemm_kernel_name(); };
    return run;
}

struct CorrectionBench {
    Rng rng{2};
    Td3 controller;
    HiroCorrection correction;
    std::vector<float> subgoal, next_state, states, actions;   // (B x 2), (B x 30), (B x c*30), (B x c*8)
    std::vector<float> relabeled;                              // (B x 2)
    std::vector<int> chosen;                                   // (B)
};

// 128 stored segments of c = 10 steps, 12 candidates: 15360 controller rows forward
BenchRun hiro_correction_b128_c10() {
    const int c = 10;
    auto b = std::make_shared<CorrectionBench>();
    b->controller = Td3(controller_config(), &b->rng);
    HiroCorrectionConfig cfg;
    cfg.state_dim = kState;
    cfg.action_dim = kAction;
    cfg.segment_length = c;
    cfg.goal_index = {0, 1};
    cfg.zeroed_index = {0, 1};
    cfg.subgoal_bound = {10.0f, 10.0f};
    cfg.max_batch = kBatch;
    b->correction = HiroCorrection(cfg, b->controller);
    for (int i = 0; i < kBatch * kGoal; ++i) b->subgoal.push_back(b->rng.uniform(-10.0f, 10.0f));
    for (int i = 0; i < kBatch * kState; ++i) b->next_state.push_back(b->rng.uniform(-5.0f, 5.0f));
    for (int i = 0; i < kBatch * c * kState; ++i) b->states.push_back(b->rng.uniform(-5.0f, 5.0f));
    for (int i = 0; i < kBatch * c * kAction; ++i) b->actions.push_back(b->rng.uniform(-30.0f, 30.0f));
    b->relabeled.resize(size_t(kBatch) * kGoal);
    b->chosen.resize(size_t(kBatch));

    BenchRun run;
    run.step = [b]() {
        b->correction.relabel(b->controller, b->subgoal.data(), b->next_state.data(),
                              b->states.data(), b->actions.data(), kBatch, &b->rng,
                              b->relabeled.data(), b->chosen.data());
    };
    const double rows = double(kBatch) * b->correction.candidate_count() * c;
    run.flops = 2.0 * rows * forward_macs(kState + kGoal, kAction);
    run.extra = []() { return std::string(" kernel=") + gemm_kernel_name(); };
    return run;
}

struct HidiActorBench {
    Rng rng{3};
    Td3 controller;
    std::unique_ptr<HidiManager> manager;
    std::vector<float> x, subgoal;   // (B x 32) manager inputs, (B x 2) relabeled subgoals
};

// The HIDI high level at state 30, goal 2, subgoal 2 (bound 10) with the spec's defaults, its GP
// fitted on 2048 pairs; one actor iteration: L_dm, the differentiable chain, Q1 and Q2, L_gp at
// 128 GP queries, backward through the chain and the critic's input, clip, Adam. Multiply-adds
// per row: 6 denoiser calls (L_dm's and the chain's 5), each forward and backward (dW and dx) at
// 3 forwards; Q1 and Q2 forward; the input gradient of one of them.
BenchRun diffusion_actor_update_b128_n5() {
    auto b = std::make_shared<HidiActorBench>();
    HrlShape shape;
    shape.state_dim = kState;
    shape.goal_dim = kGoal;
    shape.subgoal_dim = kGoal;
    shape.action_dim = kAction;
    shape.relative = false;
    shape.action_bound.assign(kAction, 30.0f);
    shape.subgoal_bound.assign(kGoal, 10.0f);
    TrainConfig config;   // hidi, the spec's defaults
    b->controller = Td3(controller_config(), &b->rng);
    b->manager = std::make_unique<HidiManager>(shape, config, b->controller, &b->rng);
    const int in = kState + kGoal;
    // GP pairs: subgoals a noisy function of the first two inputs
    float gx[kState + kGoal], gy[kGoal];
    for (int i = 0; i < config.hidi.gp_data; ++i) {
        for (float& v : gx) v = b->rng.uniform(-5.0f, 5.0f);
        gy[0] = 0.5f * gx[0] + b->rng.normal();
        gy[1] = -0.3f * gx[1] + b->rng.normal();
        b->manager->add_gp_pairs(gx, gy, 1);
    }
    const bool fitted = b->manager->refit_gp(&b->rng);
    for (int i = 0; i < kBatch * in; ++i) b->x.push_back(b->rng.uniform(-5.0f, 5.0f));
    for (int i = 0; i < kBatch * kGoal; ++i) b->subgoal.push_back(b->rng.uniform(-10.0f, 10.0f));

    BenchRun run;
    run.step = [b]() { b->manager->actor_update(b->x.data(), b->subgoal.data(), kBatch, &b->rng); };
    const double h = config.hidi.diffusion_hidden, trunk_in = kGoal + 16 + in;
    const double denoiser = 16.0 * 32 + 32 * 16 + trunk_in * h + 2 * h * h + h * kGoal;
    const double critic = forward_macs(in + kGoal, 1);
    const double critic_dx = double(kHidden) * kHidden + kHidden + double(in + kGoal) * kHidden;
    const double per_row = 6 * 3 * denoiser + 2 * critic + critic_dx;
    run.flops = 2.0 * kBatch * per_row;
    run.extra = [fitted]() {
        return std::string(" kernel=") + gemm_kernel_name() + (fitted ? " gp=fitted" : " gp=failed");
    };
    return run;
}

}  // namespace

void add_rl_benches(std::vector<Benchmark>& out) {
    out.push_back({"td3_update_b128_h300", td3_update_b128_h300});
    out.push_back({"hiro_correction_b128_c10", hiro_correction_b128_c10});
    out.push_back({"diffusion_actor_update_b128_n5", diffusion_actor_update_b128_n5});
}
