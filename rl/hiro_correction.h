// The HIRO off-policy correction (spec algorithm.md §1): relabels the subgoal of each stored
// manager transition by the candidate that best explains the low-level actions the controller
// actually took in its segment.
//
// Per segment b (states s_t .. s_{t+c-1}, actions a_t .. a_{t+c-1}, next state s_{t+c}) with
// ag(s) the state's values at goal_index, the candidates are
//   k = 0: the stored subgoal;  k = 1: delta = ag(s_{t+c}) - ag(s_t);
//   k = 2 .. draws+1: delta + draw_std * bound * z, z ~ N(0, 1), clipped to [-bound, bound]
// (z drawn from rng segment by segment, candidate by candidate, dimension by dimension). Each is
// carried along the segment as a relative subgoal, g~_0 = candidate, g~_{i+1} = ag(s_i) + g~_i -
// ag(s_{i+1}), and scored -0.5 sum_i ||a_i - pi_lo([s_i with zeroed_index set to 0 | g~_i])||^2;
// the highest score wins, the lowest index on ties.
//
// The controller's actor runs batched, on workspace sized once (relabel allocates nothing). Its
// first layer is split by input: the state part W_s s_i + b is the same for the K candidates of
// a step, so it is computed once per (segment, step) in one GEMM; each of the B x K x c rows
// then adds its goal part W_g g~_i (G multiply-adds per unit) before the activation, row by row.
// The other layers run on chunks of chunk_rows rows (products whose working set stays in L2) in
// the feature-major layout of nn/mlp.h, one row per unit: the second layer's product W2 h1^T
// (gemm_nt) transposes the row-major first layer panel by panel, the later ones are gemm_nn on
// the weights as stored; bias and ReLU happen in the products' epilogues. The result equals the
// actor's own forward up to float rounding. With two OpenMP threads, the two halves of the
// segments are scored side by side, each in its own workspace (nn/two_tasks.h), with the same
// bits as on one.
//
//   HiroCorrectionConfig cfg;
//   cfg.state_dim = 30; cfg.action_dim = 8; cfg.segment_length = 10;
//   cfg.goal_index = {0, 1}; cfg.zeroed_index = {0, 1}; cfg.subgoal_bound = {10, 10};
//   HiroCorrection correction(cfg, controller);
//   correction.relabel(controller, batch.subgoal.data(), batch.next_state.data(),
//                      batch.states.data(), batch.actions.data(), 128, &rng, relabeled, chosen);
#pragma once
#include <vector>

#include "core/rng.h"
#include "nn/cache_aligned.h"
#include "rl/td3.h"

struct HiroCorrectionConfig {
    int state_dim = 0;                 // S, the raw observation
    int action_dim = 0;                // A, the controller's action
    int segment_length = 10;           // c
    std::vector<int> goal_index;       // (G) observation indices of the achieved goal
    std::vector<int> zeroed_index;     // observation indices zeroed in the controller input (x, y)
    std::vector<float> subgoal_bound;  // (G) the draws are clipped to [-bound, bound]
    int draws = 10;                    // Gaussian candidates (K = draws + 2)
    float draw_std = 0.5f;             // their standard deviation, as a fraction of the bound
    int max_batch = 128;               // segments per call
    int chunk_rows = 512;              // controller rows per actor forward
};

class HiroCorrection {
public:
    HiroCorrection() = default;
    // controller: its actor must read S + G inputs and give A actions. Throws
    // std::runtime_error on a bad config.
    HiroCorrection(const HiroCorrectionConfig& config, const Td3& controller);

    int candidate_count() const { return config_.draws + 2; }   // K
    int goal_dim() const { return int(config_.goal_index.size()); }   // G

    // relabels B <= max_batch segments with controller's actor (the one given at construction
    // or one of the same shape):
    //   subgoal (B x G) the stored subgoals, next_state (B x S) s_{t+c},
    //   states (B x c*S) s_t .. s_{t+c-1}, actions (B x c*A) a_t .. a_{t+c-1}
    //   -> relabeled (B x G) the winning candidates, chosen (B) their indices in [0, K)
    void relabel(const Td3& controller, const float* subgoal, const float* next_state,
                 const float* states, const float* actions, int B, Rng* rng, float* relabeled,
                 int* chosen);

    // the same from given candidates (B x K x G), e.g. to score chosen ones
    void relabel_candidates(const Td3& controller, const float* candidates, const float* states,
                            const float* actions, int B, float* relabeled, int* chosen);

    // of the last call: candidates (B x K x G) and their scores (B x K)
    const float* candidates() const { return candidates_.data(); }
    const double* scores() const { return scores_.data(); }

private:
    // candidates_ (B x K x G) from the stored subgoals, the segments' start and end states
    void make_candidates(const float* subgoal, const float* next_state, const float* states,
                         int B, Rng* rng);
    // carried_ (B x K x c x G): every candidate carried along its segment
    void carry(const float* states, int B);
    // shared_ (B c x H) = the first layer's state part of every (segment, step)
    void first_layer_states(const Td3& controller, const float* states, int B);
    // the controller's activations for one chunk of rows
    struct Workspace {
        std::vector<int> step_of_row;   // (chunk_rows) the (segment, step) b c + i of each row
        CacheAlignedFloats first;       // (chunk_rows x ld_first_) first layer activations
        CacheAlignedFloats units_a;     // (widest layer x ld_units_) later activations, ping
        CacheAlignedFloats units_b;     // (widest layer x ld_units_) and pong
    };

    // the actor's output activation (A x ld_units_: before the bound, unit-major) of rows
    // [r0, r0 + n) of (b K + k) c + i, in ws
    const float* forward_rows(const Td3& controller, int r0, int n, Workspace* ws);
    // scores_ of segments [b0, b1) (their candidates, K each), chunk by chunk, in ws
    void score_segments(const Td3& controller, const float* actions, int b0, int b1,
                        Workspace* ws);
    // scores_ (B x K) of candidates_, then the winners
    void score(const Td3& controller, const float* states, const float* actions, int B,
               float* relabeled, int* chosen);

    HiroCorrectionConfig config_;
    int input_dim_ = 0;                // S + G
    std::vector<float> candidates_;    // (max_batch x K x G)
    std::vector<float> carried_;       // (max_batch x K x c x G) g~ at every step
    std::vector<double> scores_;       // (max_batch x K)
    std::vector<float> state_weight_;  // (H x S) the first layer's state columns, zeroed ones 0
    std::vector<float> goal_weight_;   // (G x H) its goal columns, transposed
    std::vector<float> shared_;        // (max_batch c x H) state part plus bias per step
    int ld_first_ = 0;                 // row stride of Workspace::first (>= H)
    int ld_units_ = 0;                 // row stride of the unit-major activations (>= chunk_rows)
    Workspace workspaces_[2];          // one per half of the segments (two threads)
};
