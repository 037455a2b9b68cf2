#include "rl/hiro_correction.h"

#include <cassert>
#include <cstring>
#include <stdexcept>
#include <string>

#include "core/gemm.h"
#include "core/vector_clones.h"
#include "nn/activation.h"
#include "nn/linear.h"
#include "nn/two_tasks.h"

HiroCorrection::HiroCorrection(const HiroCorrectionConfig& config, const Td3& controller)
    : config_(config) {
    const int S = config.state_dim, G = int(config.goal_index.size());
    if (S <= 0 || config.action_dim <= 0 || config.segment_length <= 0 || G <= 0)
        throw std::runtime_error(
            "HiroCorrection: state_dim, action_dim, segment_length and the goal indices must be "
            "given");
    if (int(config.subgoal_bound.size()) != G)
        throw std::runtime_error("HiroCorrection: subgoal_bound has " +
                                 std::to_string(config.subgoal_bound.size()) +
                                 " entries for " + std::to_string(G) + " goal dimensions");
    for (int i : config.goal_index)
        if (i < 0 || i >= S)
            throw std::runtime_error("HiroCorrection: goal index " + std::to_string(i) +
                                     " outside the observation (" + std::to_string(S) + ")");
    for (int i : config.zeroed_index)
        if (i < 0 || i >= S)
            throw std::runtime_error("HiroCorrection: zeroed index " + std::to_string(i) +
                                     " outside the observation (" + std::to_string(S) + ")");
    if (config.draws < 0 || config.max_batch <= 0 || config.chunk_rows <= 0)
        throw std::runtime_error("HiroCorrection: draws >= 0, max_batch > 0, chunk_rows > 0");
    input_dim_ = S + G;
    if (controller.actor().layer_count() < 2)
        throw std::runtime_error("HiroCorrection: the controller's actor needs a hidden layer");
    if (controller.actor().in_dim() != input_dim_ || controller.actor().out_dim() != config.action_dim)
        throw std::runtime_error("HiroCorrection: the controller maps " +
                                 std::to_string(controller.actor().in_dim()) + " inputs to " +
                                 std::to_string(controller.actor().out_dim()) +
                                 " actions, the correction needs " + std::to_string(input_dim_) +
                                 " to " + std::to_string(config.action_dim));
    const size_t K = size_t(candidate_count());
    const size_t B = size_t(config.max_batch);
    candidates_.assign(B * K * size_t(G), 0.0f);
    carried_.assign(B * K * size_t(config.segment_length) * size_t(G), 0.0f);
    scores_.assign(B * K, 0.0);
    const Mlp& actor = controller.actor();
    const size_t H = size_t(actor.layer(0).out);
    const size_t chunk = size_t(config.chunk_rows);
    state_weight_.assign(H * size_t(S), 0.0f);
    goal_weight_.assign(size_t(G) * H, 0.0f);
    shared_.assign(B * size_t(config.segment_length) * H, 0.0f);
    ld_first_ = int(round_up_to_line(H));
    ld_units_ = spread_row_stride(config.chunk_rows);
    for (Workspace& ws : workspaces_) {
        ws.step_of_row.assign(chunk, 0);
        ws.first.assign(chunk * size_t(ld_first_), 0.0f);
        ws.units_a.assign(size_t(actor.max_width()) * size_t(ld_units_), 0.0f);
        ws.units_b.assign(size_t(actor.max_width()) * size_t(ld_units_), 0.0f);
    }
}

void HiroCorrection::make_candidates(const float* subgoal, const float* next_state,
                                     const float* states, int B, Rng* rng) {
    const int S = config_.state_dim, G = goal_dim(), K = candidate_count();
    const int c = config_.segment_length;
    for (int b = 0; b < B; ++b) {
        float* cand = candidates_.data() + size_t(b) * K * G;
        const float* start = states + size_t(b) * c * S;
        const float* end = next_state + size_t(b) * S;
        // the stored subgoal, then the achieved displacement over the segment
        std::memcpy(cand, subgoal + size_t(b) * G, size_t(G) * sizeof(float));
        float* delta = cand + G;
        for (int d = 0; d < G; ++d) {
            const int i = config_.goal_index[size_t(d)];
            delta[d] = end[i] - start[i];
        }
        // Gaussian draws around the displacement, clipped to the bounds
        for (int k = 2; k < K; ++k)
            for (int d = 0; d < G; ++d) {
                const float bound = config_.subgoal_bound[size_t(d)];
                const float v = delta[d] + (config_.draw_std * bound) * rng->normal();
                cand[k * G + d] = v < -bound ? -bound : (v > bound ? bound : v);
            }
    }
}

void HiroCorrection::carry(const float* states, int B) {
    const int S = config_.state_dim, G = goal_dim(), K = candidate_count();
    const int c = config_.segment_length;
    for (int b = 0; b < B; ++b) {
        const float* seg = states + size_t(b) * c * S;
        for (int k = 0; k < K; ++k) {
            const size_t bk = size_t(b) * K + k;
            float* g = carried_.data() + bk * c * G;
            std::memcpy(g, candidates_.data() + bk * G, size_t(G) * sizeof(float));
            // g~_{i+1} = ag(s_i) + g~_i - ag(s_{i+1})
            for (int i = 0; i + 1 < c; ++i)
                for (int d = 0; d < G; ++d) {
                    const int j = config_.goal_index[size_t(d)];
                    g[(i + 1) * G + d] = (seg[i * S + j] + g[i * G + d]) - seg[(i + 1) * S + j];
                }
        }
    }
}

void HiroCorrection::first_layer_states(const Td3& controller, const float* states, int B) {
    const int S = config_.state_dim, G = goal_dim();
    const MlpLayer& first = controller.actor().layer(0);
    const float* W = controller.actor_params().values() + first.weight;   // (H x (S + G))
    const float* bias = controller.actor_params().values() + first.bias;  // (H)
    const int H = first.out;
    // W split by input: state columns (the zeroed ones set to 0), goal columns transposed
    for (int h = 0; h < H; ++h) {
        std::memcpy(state_weight_.data() + size_t(h) * S, W + size_t(h) * input_dim_,
                    size_t(S) * sizeof(float));
        for (int z : config_.zeroed_index) state_weight_[size_t(h) * S + size_t(z)] = 0.0f;
        for (int d = 0; d < G; ++d)
            goal_weight_[size_t(d) * H + size_t(h)] = W[size_t(h) * input_dim_ + S + d];
    }
    // shared (B c x H) = states (B c x S) W_s^T + b
    linear_forward(states, state_weight_.data(), bias, B * config_.segment_length, S, H,
                   shared_.data());
}

namespace {

// z (n x ldz) for n rows: z[j][h] = shared[step[j]][h] + g_0 w_0[h], then + g_d w_d[h] for
// d = 1 .. G - 1 (g = goals + j G; shared (. x H), w (G x H)); then the ReLU when relu
VECTOR_CLONES void first_layer_goals(int n, int H, int G, const float* __restrict__ shared,
                                     const int* __restrict__ step, const float* __restrict__ goals,
                                     const float* __restrict__ w, bool relu,
                                     float* __restrict__ z, int ldz) {
    for (int j = 0; j < n; ++j) {
        float* zj = z + size_t(j) * ldz;
        const float* s = shared + size_t(step[j]) * H;
        const float* g = goals + size_t(j) * G;
        const float g0 = g[0];
        for (int h = 0; h < H; ++h) zj[h] = s[h] + g0 * w[h];
        for (int d = 1; d < G; ++d) {
            const float gd = g[d];
            const float* wd = w + size_t(d) * H;
            for (int h = 0; h < H; ++h) zj[h] += gd * wd[h];
        }
        if (relu)
            for (int h = 0; h < H; ++h) zj[h] = zj[h] > 0.0f ? zj[h] : 0.0f;
    }
}

}  // namespace

const float* HiroCorrection::forward_rows(const Td3& controller, int r0, int n, Workspace* ws) {
    const Mlp& actor = controller.actor();
    const float* params = controller.actor_params().values();
    const int G = goal_dim(), K = candidate_count(), c = config_.segment_length;
    const int H = actor.layer(0).out;
    // first layer, row by row: the step's shared state part plus this row's goal part, then the
    // activation (the ReLU in the same pass)
    const Activation first_act = actor.activation(0);
    for (int j = 0; j < n; ++j) {
        const int r = r0 + j;
        ws->step_of_row[size_t(j)] = r / c / K * c + r % c;
    }
    float* z = ws->first.data();
    first_layer_goals(n, H, G, shared_.data(), ws->step_of_row.data(),
                      carried_.data() + size_t(r0) * G, goal_weight_.data(),
                      first_act == Activation::relu, z, ld_first_);
    if (first_act != Activation::relu)
        for (int j = 0; j < n; ++j)
            activation_forward(first_act, z + size_t(j) * ld_first_, z + size_t(j) * ld_first_, H);
    // the other layers unit-major, y (units x n) = W x + b, then the activation (the ReLU in
    // the product's epilogue), ping-pong between two buffers; layer 1 reads the row-major first
    // layer as the transposed operand
    float* cur = ws->units_a.data();
    float* other = ws->units_b.data();
    for (int l = 1; l < actor.layer_count(); ++l) {
        const MlpLayer& layer = actor.layer(l);
        const Activation act = actor.activation(l);
        GemmEpilogue e;
        e.row_bias = params + layer.bias;
        e.relu = act == Activation::relu;
        const float* W = params + layer.weight;
        float* y = l == 1 ? cur : other;
        if (l == 1)
            gemm_nt(layer.out, n, layer.in, W, layer.in, z, ld_first_, y, ld_units_, false, e);
        else
            gemm_nn(layer.out, n, layer.in, W, layer.in, cur, ld_units_, y, ld_units_, false, e);
        if (act != Activation::relu)
            for (int u = 0; u < layer.out; ++u) {
                float* row = y + size_t(u) * ld_units_;
                activation_forward(act, row, row, n);
            }
        if (y == other) {
            other = cur;
            cur = y;
        }
    }
    return cur;
}

void HiroCorrection::score_segments(const Td3& controller, const float* actions, int b0, int b1,
                                    Workspace* ws) {
    const int A = config_.action_dim, K = candidate_count(), c = config_.segment_length;
    const float* bound = controller.config().action_bound.data();
    // the controller on every row r = (b K + k) c + i of these segments, chunk by chunk;
    // -0.5 ||a_i - pi||^2 added to the row's candidate, i in increasing order
    const int end = b1 * K * c;
    for (int r0 = b0 * K * c; r0 < end; r0 += config_.chunk_rows) {
        const int n = end - r0 < config_.chunk_rows ? end - r0 : config_.chunk_rows;
        const float* unit = forward_rows(controller, r0, n, ws);   // (A x ld_units_)
        for (int j = 0; j < n; ++j) {
            const int r = r0 + j, i = r % c, bk = r / c, b = bk / K;
            const float* a = actions + (size_t(b) * c + i) * A;
            double err = 0.0;
            for (int d = 0; d < A; ++d) {
                const float predicted = unit[size_t(d) * ld_units_ + j] * bound[d];
                const double e = double(a[d]) - double(predicted);
                err += e * e;
            }
            scores_[size_t(bk)] -= 0.5 * err;
        }
    }
}

void HiroCorrection::score(const Td3& controller, const float* states, const float* actions,
                           int B, float* relabeled, int* chosen) {
    const int G = goal_dim(), K = candidate_count();
    assert(controller.actor().in_dim() == input_dim_ &&
           size_t(controller.actor().layer(0).out) * config_.state_dim == state_weight_.size());
    carry(states, B);
    first_layer_states(controller, states, B);
    for (size_t i = 0; i < size_t(B) * K; ++i) scores_[i] = 0.0;
    // the two halves of the segments (each score is summed within one half, in the same order
    // either way) on two threads when the caller has them
    const int half = (B + 1) / 2;
    run_two_tasks([&](int part) {
        if (part == 0) score_segments(controller, actions, 0, half, &workspaces_[0]);
        else score_segments(controller, actions, half, B, &workspaces_[1]);
    });

    // the best candidate of each segment, the first on ties
    for (int b = 0; b < B; ++b) {
        const double* s = scores_.data() + size_t(b) * K;
        int best = 0;
        for (int k = 1; k < K; ++k)
            if (s[k] > s[best]) best = k;
        chosen[b] = best;
        std::memcpy(relabeled + size_t(b) * G, candidates_.data() + (size_t(b) * K + best) * G,
                    size_t(G) * sizeof(float));
    }
}

void HiroCorrection::relabel(const Td3& controller, const float* subgoal, const float* next_state,
                             const float* states, const float* actions, int B, Rng* rng,
                             float* relabeled, int* chosen) {
    assert(B > 0 && B <= config_.max_batch);
    make_candidates(subgoal, next_state, states, B, rng);
    score(controller, states, actions, B, relabeled, chosen);
}

void HiroCorrection::relabel_candidates(const Td3& controller, const float* candidates,
                                        const float* states, const float* actions, int B,
                                        float* relabeled, int* chosen) {
    assert(B > 0 && B <= config_.max_batch);
    std::memcpy(candidates_.data(), candidates,
                size_t(B) * candidate_count() * goal_dim() * sizeof(float));
    score(controller, states, actions, B, relabeled, chosen);
}
