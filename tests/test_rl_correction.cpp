// HIRO off-policy correction:
// - a constructed controller whose action is a known one-to-one function of its subgoal input
//   (pi = 2 tanh(g / 4) per dimension, plus a dependence on x,y that the zeroing must remove), and
//   segments whose stored actions that controller took under one chosen candidate carried
//   along moving states: the stored subgoal, the achieved displacement, one Gaussian draw.
//   The correction must give that candidate the score 0 and pick it;
// - ties (the stored subgoal equal to the displacement; draws all clipped to the same corner):
//   the lowest index wins;
// - the candidates: the draws replayed from the same seed, clipped to the bounds;
// - every score against a brute-force scalar loop (one controller row at a time), at full size
//   too (state 30, 300-300 controller, c = 10), with 2-D and 3-D goals (x,y zeroed, z kept), and
//   with chunks that split segments;
// - relabel allocates nothing (this binary counts operator new);
// - one and two threads give the same scores, bit for bit.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "core/rng.h"
#include "rl/hiro_correction.h"
#include "rl/td3.h"
#include "tests/alloc_counter.h"
#include "tests/check.h"


namespace {

// segments of B rows: states (B x c*S), actions (B x c*A), next states (B x S), subgoals (B x G)
struct Segments {
    int B, c, S, A, G;
    std::vector<float> states, actions, next_state, subgoal;
    Segments(int B_, int c_, int S_, int A_, int G_)
        : B(B_), c(c_), S(S_), A(A_), G(G_), states(size_t(B_ * c_ * S_)),
          actions(size_t(B_ * c_ * A_)), next_state(size_t(B_ * S_)), subgoal(size_t(B_ * G_)) {}
    float* state(int b, int i) { return &states[size_t((b * c + i) * S)]; }
    float* action(int b, int i) { return &actions[size_t((b * c + i) * A)]; }
};

// a random walk per segment: coordinates in goal_index move by up to 1 per step
void random_walks(Segments* seg, const std::vector<int>& goal_index, Rng* rng) {
    for (int b = 0; b < seg->B; ++b) {
        for (int j = 0; j < seg->S; ++j) seg->state(b, 0)[j] = rng->uniform(-1.0f, 1.0f);
        for (int i : goal_index) seg->state(b, 0)[i] = rng->uniform(-5.0f, 5.0f);
        for (int i = 1; i <= seg->c; ++i) {
            float* next = i < seg->c ? seg->state(b, i) : &seg->next_state[size_t(b * seg->S)];
            for (int j = 0; j < seg->S; ++j) next[j] = rng->uniform(-1.0f, 1.0f);
            for (int k : goal_index) next[k] = seg->state(b, i - 1)[k] + rng->uniform(-1.0f, 1.0f);
        }
        for (int d = 0; d < seg->G; ++d) seg->subgoal[size_t(b * seg->G + d)] = rng->uniform(-8.0f, 8.0f);
    }
}

// controller input (S + G) for step i of segment b under the carried subgoal g
void controller_row(Segments* seg, int b, int i, const std::vector<int>& zeroed, const float* g,
                    float* row) {
    std::memcpy(row, seg->state(b, i), size_t(seg->S) * sizeof(float));
    for (int z : zeroed) row[z] = 0.0f;
    std::memcpy(row + seg->S, g, size_t(seg->G) * sizeof(float));
}

// g <- ag(s_i) + g - ag(s_{i+1}), the relative carry, written out independently
void carry(Segments* seg, int b, int i, const std::vector<int>& goal_index, float* g) {
    for (int d = 0; d < seg->G; ++d) {
        const int k = goal_index[size_t(d)];
        g[d] = (seg->state(b, i)[k] + g[d]) - seg->state(b, i + 1)[k];
    }
}

// The correction's actor forward splits the first layer (state part shared by the candidates,
// goal part per row), so its actions differ from Td3::act's by float rounding (about 1e-7 of the
// bound); a score, a sum of c*A squared differences, then differs by about 1e-7 of its size.
void check_score(double got, double want) { CHECK_NEAR(got, want, 1e-5 * (1 + std::fabs(want))); }

// the brute-force scores (B x K): one controller row at a time
std::vector<double> brute_force_scores(Td3* controller, Segments* seg, const float* candidates,
                                       int K, const std::vector<int>& goal_index,
                                       const std::vector<int>& zeroed) {
    std::vector<double> scores(size_t(seg->B * K), 0.0);
    std::vector<float> row(size_t(seg->S + seg->G)), a(size_t(seg->A)), g(size_t(seg->G));
    for (int b = 0; b < seg->B; ++b)
        for (int k = 0; k < K; ++k) {
            std::memcpy(g.data(), candidates + size_t((b * K + k) * seg->G), size_t(seg->G) * sizeof(float));
            double s = 0.0;
            for (int i = 0; i < seg->c; ++i) {
                controller_row(seg, b, i, zeroed, g.data(), row.data());
                controller->act(row.data(), 1, a.data());
                for (int j = 0; j < seg->A; ++j) {
                    const double e = double(seg->action(b, i)[j]) - double(a[size_t(j)]);
                    s -= 0.5 * e * e;
                }
                if (i + 1 < seg->c) carry(seg, b, i, goal_index, g.data());
            }
            scores[size_t(b * K + k)] = s;
        }
    return scores;
}

// the stored actions of segment b: the controller's own under candidate g carried along
void act_under(Td3* controller, Segments* seg, int b, const float* g0,
               const std::vector<int>& goal_index, const std::vector<int>& zeroed) {
    std::vector<float> row(size_t(seg->S + seg->G)), g(g0, g0 + seg->G);
    for (int i = 0; i < seg->c; ++i) {
        controller_row(seg, b, i, zeroed, g.data(), row.data());
        controller->act(row.data(), 1, seg->action(b, i));
        if (i + 1 < seg->c) carry(seg, b, i, goal_index, g.data());
    }
}

void constructed_case() {
    const int S = 5, G = 2, A = 2, c = 5, B = 6, K = 12;
    const std::vector<int> xy = {0, 1};
    Td3Config tc;
    tc.input_dim = S + G;
    tc.action_dim = A;
    tc.action_bound = {2.0f, 2.0f};
    tc.hidden = 4;
    tc.max_batch = 8;
    Rng init(1);
    Td3 controller(tc, &init);
    // input [s0..s4, gx, gy]: hidden units relu(+-(g_x + 0.3 x)), relu(+-(g_y + 0.3 y)), an
    // identity second layer, output 0.25 (h0 - h1), 0.25 (h2 - h3): pi = 2 tanh((g + 0.3 xy) / 4),
    // which is 2 tanh(g / 4) once x,y are zeroed
    std::vector<float> p(size_t(controller.actor_params().size()), 0.0f);
    CHECK(p.size() == size_t(4 * 7 + 4 + 16 + 4 + 2 * 4 + 2));
    float* W0 = p.data();
    const float sign[4] = {1, -1, 1, -1};
    for (int h = 0; h < 4; ++h) {
        W0[h * 7 + 5 + h / 2] = sign[h];
        W0[h * 7 + h / 2] = 0.3f * sign[h];
    }
    float* W1 = p.data() + 32;
    for (int h = 0; h < 4; ++h) W1[h * 4 + h] = 1.0f;
    float* W2 = p.data() + 52;
    W2[0] = 0.25f, W2[1] = -0.25f, W2[4 + 2] = 0.25f, W2[4 + 3] = -0.25f;
    std::copy(p.begin(), p.end(), controller.actor_params().values());

    HiroCorrectionConfig cfg;
    cfg.state_dim = S;
    cfg.action_dim = A;
    cfg.segment_length = c;
    cfg.goal_index = xy;
    cfg.zeroed_index = xy;
    cfg.subgoal_bound = {10.0f, 10.0f};
    cfg.max_batch = 8;
    cfg.chunk_rows = 50;   // chunks end inside candidates and segments
    HiroCorrection correction(cfg, controller);
    CHECK(correction.candidate_count() == K);

    Segments seg(B, c, S, A, G);
    Rng data(2);
    random_walks(&seg, xy, &data);
    // segment 3: the stored subgoal is the displacement itself (a tie of candidates 0 and 1)
    for (int d = 0; d < G; ++d)
        seg.subgoal[size_t(3 * G + d)] = seg.next_state[size_t(3 * S + d)] - seg.state(3, 0)[d];
    // segment 4: a displacement far outside the bounds, so every draw clips to (10, -10)
    seg.next_state[size_t(4 * S + 0)] = seg.state(4, 0)[0] + 40.0f;
    seg.next_state[size_t(4 * S + 1)] = seg.state(4, 0)[1] - 40.0f;

    // the candidates, replayed: stored, displacement, clip(displacement + 5 z)
    std::vector<float> want(size_t(B * K * G));
    Rng draws(3), replay(3);
    for (int b = 0; b < B; ++b)
        for (int k = 0; k < K; ++k)
            for (int d = 0; d < G; ++d) {
                const float delta = seg.next_state[size_t(b * S + d)] - seg.state(b, 0)[d];
                float v = k == 0 ? seg.subgoal[size_t(b * G + d)] : delta;
                if (k >= 2) {
                    v = delta + (0.5f * 10.0f) * replay.normal();
                    v = v < -10.0f ? -10.0f : (v > 10.0f ? 10.0f : v);
                }
                want[size_t((b * K + k) * G + d)] = v;
            }

    // the stored actions: segment b acted under candidate truth[b]; segment 5 acted at random
    const int truth[5] = {0, 1, 5, 0, 2};
    for (int b = 0; b < 5; ++b) act_under(&controller, &seg, b, &want[size_t((b * K + truth[b]) * G)], xy, xy);
    for (int i = 0; i < c; ++i)
        for (int j = 0; j < A; ++j) seg.action(5, i)[j] = data.uniform(-2.0f, 2.0f);

    std::vector<float> relabeled(size_t(B * G));
    std::vector<int> chosen(static_cast<size_t>(B));
    correction.relabel(controller, seg.subgoal.data(), seg.next_state.data(), seg.states.data(),
                       seg.actions.data(), B, &draws, relabeled.data(), chosen.data());

    // candidates exactly as replayed, the draws inside the bounds, segment 4's all at the corner
    for (size_t i = 0; i < want.size(); ++i) CHECK(correction.candidates()[i] == want[i]);
    for (int b = 0; b < B; ++b)
        for (int k = 2; k < K; ++k)
            for (int d = 0; d < G; ++d)
                CHECK(std::fabs(correction.candidates()[(b * K + k) * G + d]) <= 10.0f);
    for (int k = 2; k < K; ++k) {
        CHECK(correction.candidates()[(4 * K + k) * G + 0] == 10.0f);
        CHECK(correction.candidates()[(4 * K + k) * G + 1] == -10.0f);
    }

    // the explaining candidate scores 0 (up to the float rounding of the correction's split first
    // layer against the actor's own forward) and is chosen; distinct candidates score clearly less
    const double* score = correction.scores();
    for (int b = 0; b < 5; ++b) {
        CHECK(chosen[size_t(b)] == truth[b]);
        CHECK(score[b * K + truth[b]] <= 0.0 && score[b * K + truth[b]] > -1e-10);
        for (int d = 0; d < G; ++d)
            CHECK(relabeled[size_t(b * G + d)] == want[size_t((b * K + truth[b]) * G + d)]);
    }
    for (int k = 0; k < K; ++k)
        if (k != 5) CHECK(score[2 * K + k] < -1e-3);
    // ties: exactly equal scores, the lowest index wins
    CHECK(score[3 * K + 0] == score[3 * K + 1]);
    for (int k = 3; k < K; ++k) CHECK(score[4 * K + k] == score[4 * K + 2]);
    CHECK(score[4 * K + 1] < -1e-3);

    // every score against the brute-force loop, and the argmax (first wins) of those
    const std::vector<double> brute = brute_force_scores(&controller, &seg, want.data(), K, xy, xy);
    for (int i = 0; i < B * K; ++i) check_score(score[i], brute[size_t(i)]);
    int best = 0;
    for (int k = 1; k < K; ++k)
        if (brute[size_t(5 * K + k)] > brute[size_t(5 * K + best)]) best = k;
    CHECK(chosen[5] == best);

    // given candidates: the same scores and choices
    std::vector<float> relabeled2(relabeled.size());
    std::vector<int> chosen2(chosen.size());
    correction.relabel_candidates(controller, want.data(), seg.states.data(), seg.actions.data(), B,
                                  relabeled2.data(), chosen2.data());
    CHECK(chosen2 == chosen && relabeled2 == relabeled);

    // not zeroing x,y would change the controller's actions: the zeroing is what makes score 0
    HiroCorrectionConfig unzeroed = cfg;
    unzeroed.zeroed_index.clear();
    HiroCorrection wrong(unzeroed, controller);
    wrong.relabel_candidates(controller, want.data(), seg.states.data(), seg.actions.data(), B,
                             relabeled2.data(), chosen2.data());
    CHECK(wrong.scores()[0 * K + truth[0]] < -1e-4);
}

// a full-size controller on random segments, batched against brute force
void full_size_case(const std::vector<int>& goal_index, int chunk_rows) {
    const int S = 30, A = 8, c = 10, B = 8, G = int(goal_index.size());
    const std::vector<int> xy = {0, 1};
    Td3Config tc;
    tc.input_dim = S + G;
    tc.action_dim = A;
    tc.action_bound.assign(A, 30.0f);
    Rng init(4);
    Td3 controller(tc, &init);

    HiroCorrectionConfig cfg;
    cfg.state_dim = S;
    cfg.action_dim = A;
    cfg.segment_length = c;
    cfg.goal_index = goal_index;
    cfg.zeroed_index = xy;
    cfg.subgoal_bound.assign(size_t(G), 10.0f);
    if (G == 3) cfg.subgoal_bound[2] = 0.5f;
    cfg.max_batch = B;
    cfg.chunk_rows = chunk_rows;
    HiroCorrection correction(cfg, controller);
    const int K = correction.candidate_count();

    Segments seg(B, c, S, A, G);
    Rng data(5);
    random_walks(&seg, goal_index, &data);
    // actions near what the controller does under the stored subgoal, plus noise, so the scores
    // are of a realistic size and differ between candidates
    for (int b = 0; b < B; ++b) act_under(&controller, &seg, b, &seg.subgoal[size_t(b * G)], goal_index, xy);
    for (float& a : seg.actions) a += data.normal(0.0f, 0.5f);

    std::vector<float> relabeled(size_t(B * G));
    std::vector<int> chosen(static_cast<size_t>(B));
    Rng draws(6);
    correction.relabel(controller, seg.subgoal.data(), seg.next_state.data(), seg.states.data(),
                       seg.actions.data(), B, &draws, relabeled.data(), chosen.data());
    const std::vector<float> candidates(correction.candidates(), correction.candidates() + B * K * G);
    const std::vector<double> brute =
        brute_force_scores(&controller, &seg, candidates.data(), K, goal_index, xy);
    int decided = 0;
    for (int b = 0; b < B; ++b) {
        int best = 0;
        for (int k = 0; k < K; ++k) {
            const double want = brute[size_t(b * K + k)];
            check_score(correction.scores()[b * K + k], want);
            if (want > brute[size_t(b * K + best)]) best = k;
        }
        // the choice must agree wherever the runner-up is not within the scores' tolerance
        double runner_up = -1e300;
        for (int k = 0; k < K; ++k)
            if (k != best) runner_up = std::max(runner_up, brute[size_t(b * K + k)]);
        const double best_score = brute[size_t(b * K + best)];
        if (best_score - runner_up > 1e-4 * (1 + std::fabs(best_score))) {
            CHECK(chosen[size_t(b)] == best);
            decided += 1;
        }
        const int pick = chosen[size_t(b)];
        for (int d = 0; d < G; ++d)
            CHECK(relabeled[size_t(b * G + d)] == candidates[size_t((b * K + pick) * G + d)]);
    }
    CHECK(decided >= B - 1);
    // the 3-D goal's z draws are clipped to their own bound
    if (G == 3)
        for (int b = 0; b < B; ++b)
            for (int k = 2; k < K; ++k) CHECK(std::fabs(candidates[size_t((b * K + k) * G + 2)]) <= 0.5f);

    // a second call allocates nothing
    const long before = allocation_count();
    correction.relabel(controller, seg.subgoal.data(), seg.next_state.data(), seg.states.data(),
                       seg.actions.data(), B, &draws, relabeled.data(), chosen.data());
    CHECK(allocation_count() == before);

    // the same candidates on one and on two threads: the same scores, bit for bit
    std::vector<double> per_threads[2];
    for (const int threads : {1, 2}) {
#ifdef _OPENMP
        omp_set_num_threads(threads);
#endif
        correction.relabel_candidates(controller, candidates.data(), seg.states.data(),
                                      seg.actions.data(), B, relabeled.data(), chosen.data());
        per_threads[threads - 1].assign(correction.scores(), correction.scores() + B * K);
    }
#ifdef _OPENMP
    omp_set_num_threads(1);
#endif
    CHECK(per_threads[0] == per_threads[1]);
}

}  // namespace

int main() {
    constructed_case();
    full_size_case({0, 1}, 512);
    full_size_case({0, 1}, 70);
    full_size_case({0, 1, 2}, 512);
    std::printf("test_rl_correction: ok\n");
    return 0;
}
