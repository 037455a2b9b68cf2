#include "rl/hiro_correction.h"

#include <cassert>
#include <cstring>
#include <stdexcept>
#include <string>

#include "nn/activation.h"
#include "nn/linear.h"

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
    hidden_a_.assign(chunk * size_t(actor.max_width()), 0.0f);
    hidden_b_.assign(chunk * size_t(actor.max_width()), 0.0f);
    predicted_.assign(chunk * size_t(config.action_dim), 0.0f);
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

void HiroCorrection::forward_rows(const Td3& controller, int r0, int n) {
    const Mlp& actor = controller.actor();
    const float* params = controller.actor_params().values();
    const int G = goal_dim(), K = candidate_count(), c = config_.segment_length;
    const int H = actor.layer(0).out;
    // first layer: the step's shared state part plus this row's goal part, then the activation
    for (int j = 0; j < n; ++j) {
        const int r = r0 + j, i = r % c, b = r / c / K;
        float* z = hidden_a_.data() + size_t(j) * H;
        const float* shared = shared_.data() + (size_t(b) * c + i) * H;
        const float* g = carried_.data() + size_t(r) * G;
        const float* w = goal_weight_.data();
        for (int h = 0; h < H; ++h) z[h] = shared[h] + g[0] * w[h];
        for (int d = 1; d < G; ++d) {
            const float gd = g[d];
            w = goal_weight_.data() + size_t(d) * H;
            for (int h = 0; h < H; ++h) z[h] += gd * w[h];
        }
    }
    activation_forward(actor.activation(0), hidden_a_.data(), hidden_a_.data(), n * H);
    // the other layers, ping-pong between the two buffers
    float* in = hidden_a_.data();
    float* out = hidden_b_.data();
    for (int l = 1; l < actor.layer_count(); ++l) {
        const MlpLayer& layer = actor.layer(l);
        linear_forward(in, params + layer.weight, params + layer.bias, n, layer.in, layer.out, out);
        activation_forward(actor.activation(l), out, out, n * layer.out);
        float* swap = in;
        in = out;
        out = swap;
    }
    // actions = output times the bound
    const int A = config_.action_dim;
    const float* bound = controller.config().action_bound.data();
    for (int j = 0; j < n; ++j)
        for (int d = 0; d < A; ++d) predicted_[size_t(j) * A + d] = in[size_t(j) * A + d] * bound[d];
}

void HiroCorrection::score(const Td3& controller, const float* states, const float* actions,
                           int B, float* relabeled, int* chosen) {
    const int A = config_.action_dim, G = goal_dim();
    const int K = candidate_count(), c = config_.segment_length;
    assert(controller.actor().in_dim() == input_dim_ &&
           size_t(controller.actor().layer(0).out) * config_.state_dim == state_weight_.size());
    carry(states, B);
    first_layer_states(controller, states, B);

    // the controller on every row r = (b K + k) c + i, chunk by chunk; -0.5 ||a_i - pi||^2
    // added to the row's candidate
    const int total = B * K * c;
    for (size_t i = 0; i < size_t(B) * K; ++i) scores_[i] = 0.0;
    for (int r0 = 0; r0 < total; r0 += config_.chunk_rows) {
        const int n = total - r0 < config_.chunk_rows ? total - r0 : config_.chunk_rows;
        forward_rows(controller, r0, n);
        for (int j = 0; j < n; ++j) {
            const int r = r0 + j, i = r % c, bk = r / c, b = bk / K;
            const float* a = actions + (size_t(b) * c + i) * A;
            const float* p = predicted_.data() + size_t(j) * A;
            double err = 0.0;
            for (int d = 0; d < A; ++d) {
                const double e = double(a[d]) - double(p[d]);
                err += e * e;
            }
            scores_[size_t(bk)] -= 0.5 * err;
        }
    }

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
