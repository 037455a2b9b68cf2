// HidiManager, the HIDI high level and its variants, on a small task shape (state 4, goal 2,
// subgoal bounds 2 and 3, small networks):
// (1) L_gp and L_dpg and their gradients on hand-computed cases;
// (2) the whole actor loss L_dm + psi L_gp + eta L_dpg (with both values of the Q1/Q2 swap) and
//     hiro-gp's -mean Q1 + psi L_gp against a double-precision computation written here from
//     the spec's formulas (tests/diffusion_reference.h for the chain and L_dm), and their
//     gradients w.r.t. sampled actor parameters against its central differences, every random
//     draw fixed;
// (3) the selection rule: epsilon 1 gives the GP mean (once fitted, also at evaluation unless
//     eval-selection is off), epsilon 0 never, 0.1 at a binomial rate; hidi-a never; hidi-eps
//     gives uniform subgoals in the bounds;
// (4) the EMA schedule: no EMA step before ema-start, then one every ema-every updates, each
//     the polyak average;
// (5) a failed GP refit keeps the previous posterior, is counted, and training continues;
// (6) hiro-gp before its GP is fitted is HiroManager bit for bit; a checkpoint continues bit
//     for bit, a mismatched one is refused changing nothing; nothing is allocated per decision,
//     update or refit (this binary counts operator new, tests/alloc_counter.h);
// (7) decisions follow the actor: after an update, a write through actor_params() and a load,
//     a decision is the chain sampled on the actor's current parameters.
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "core/rng.h"
#include "core/tensor_file.h"
#include "rl/hidi_manager.h"
#include "rl/hiro_manager.h"
#include "tests/alloc_counter.h"
#include "tests/check.h"
#include "tests/diffusion_reference.h"

namespace {

constexpr int S = 4, D = 2, G = 2, A = 2, C = 2, IN = S + D;
const float kBound[G] = {2.0f, 3.0f};

HrlShape small_shape() {
    HrlShape s;
    s.state_dim = S;
    s.goal_dim = D;
    s.subgoal_dim = G;
    s.action_dim = A;
    s.c = C;
    s.episode_length = 10;
    s.relative = true;
    s.goal_index = {0, 1};
    s.zeroed_index = {0, 1};
    s.action_bound.assign(A, 1.0f);
    s.subgoal_bound.assign(kBound, kBound + G);
    s.low_noise = 0.1f;
    s.high_noise = 0.5f;
    return s;
}

TrainConfig small_config(const std::string& method) {
    TrainConfig c;
    c.method = method;
    c.high.hidden = 16;
    c.high.batch = 8;
    c.low.hidden = 16;
    c.hidi.diffusion_hidden = 16;
    c.hidi.gp_inducing = 8;
    c.hidi.gp_data = 64;
    c.hidi.gp_refit_every = 10;
    c.hidi.ema_start = 4;
    c.hidi.ema_every = 2;
    return c;
}

Td3 small_controller(Rng* rng) {
    Td3Config c;
    c.input_dim = S + G;
    c.action_dim = A;
    c.action_bound.assign(A, 1.0f);
    c.hidden = 16;
    c.max_batch = 8;
    return Td3(c, rng);
}

// one manager input (IN) and the subgoal the GP data pairs with it: a smooth function of it
void random_pair(Rng* rng, float* x, float* g) {
    for (int k = 0; k < IN; ++k) x[k] = rng->uniform(-2.0f, 2.0f);
    g[0] = 0.8f * x[0] - 0.4f * x[4] + 0.05f * rng->normal();
    g[1] = -0.6f * x[1] + 0.3f * x[2] * x[3] + 0.05f * rng->normal();
}

void add_random_pairs(HidiManager* m, int n, Rng* rng) {
    float x[IN], g[G];
    for (int i = 0; i < n; ++i) {
        random_pair(rng, x, g);
        m->add_gp_pairs(x, g, 1);
    }
}

// a manager replay of random segments
std::unique_ptr<HighReplayBuffer> random_buffer(int n, Rng* rng) {
    auto buf = std::make_unique<HighReplayBuffer>(100, S, D, G, A, C);
    std::vector<float> s(S), goal(D), sub(G), s2(S), states(C * S), actions(C * A);
    for (int i = 0; i < n; ++i) {
        for (float& v : s) v = rng->uniform(-2.0f, 2.0f);
        for (float& v : goal) v = rng->uniform(-2.0f, 2.0f);
        for (int d = 0; d < G; ++d) sub[size_t(d)] = rng->uniform(-kBound[d], kBound[d]);
        for (float& v : s2) v = rng->uniform(-2.0f, 2.0f);
        for (float& v : states) v = rng->uniform(-2.0f, 2.0f);
        for (float& v : actions) v = rng->uniform(-1.0f, 1.0f);
        buf->add(s.data(), goal.data(), sub.data(), rng->uniform(-1.0f, 0.0f), s2.data(), i % 7 == 6,
                 states.data(), actions.data());
    }
    return buf;
}

std::vector<uint8_t> checkpoint_bytes(const HighLevel& m) {
    TensorFileWriter w;
    m.save(&w, "high");
    return w.serialize();
}

// ---- (1) the two loss terms on hand-computed cases

void loss_terms() {
    // L_gp: rows (1, 2) and (-1, 0.5) at means (0.5, 1) and (0, 0), variances 0.25 and 2:
    // row sums 1.25 / 0.5 = 2.5 and 1.25 / 4 = 0.3125, mean 1.40625; gradient (g0 - mu) / (B var)
    const float g0[4] = {1.0f, 2.0f, -1.0f, 0.5f};
    const double mean[4] = {0.5, 1.0, 0.0, 0.0};
    const double var[2] = {0.25, 2.0};
    float d[4] = {10.0f, 0.0f, 0.0f, -1.0f};   // added to
    const double l = gp_prior_loss(g0, mean, var, 2, 2, 3.0f, d);
    CHECK_NEAR(l, 1.40625, 1e-12);
    const double want[4] = {10.0 + 3 * 1.0, 3 * 2.0, 3 * -0.25, -1.0 + 3 * 0.125};
    for (int k = 0; k < 4; ++k) CHECK_NEAR(d[k], want[k], 1e-6);

    // L_dpg: qa (1, 3), qb (-2, 2): -2 / 2 = -1; dL/dqa_b = -1 / (B mean |qb|) = -0.25, times 5
    const float qa[2] = {1.0f, 3.0f}, qb[2] = {-2.0f, 2.0f};
    float dq[2] = {7.0f, 7.0f};   // overwritten
    CHECK_NEAR(dpg_loss(qa, qb, 2, 5.0f, dq), -1.0, 1e-12);
    CHECK_NEAR(dq[0], -1.25, 1e-7);
    CHECK_NEAR(dq[1], -1.25, 1e-7);
}

// ---- (2) the whole actor loss against a double reference

// Q (B) of one critic for (x (B x IN), g (B x G)); params the critic store's values
std::vector<double> ref_q(const Mlp& q, const std::vector<double>& params, const std::vector<double>& x,
                          const std::vector<double>& g, int B) {
    std::vector<double> xa;
    for (int b = 0; b < B; ++b) {
        xa.insert(xa.end(), x.begin() + b * IN, x.begin() + (b + 1) * IN);
        xa.insert(xa.end(), g.begin() + b * G, g.begin() + (b + 1) * G);
    }
    return ref_mlp_forward(q, params, xa, B);
}

double ref_gp_loss(const std::vector<double>& g0, const std::vector<double>& mean,
                   const std::vector<double>& var, int B) {
    double sum = 0.0;
    for (int b = 0; b < B; ++b)
        for (int d = 0; d < G; ++d) {
            const double e = g0[size_t(b * G + d)] - mean[size_t(b * G + d)];
            sum += e * e / (2.0 * var[size_t(b)]);
        }
    return sum / B;
}

double mean_of(const std::vector<double>& v) {
    double s = 0.0;
    for (double x : v) s += x;
    return s / double(v.size());
}

// the store indices checked: a few weights and biases of every layer of each network
std::vector<int> sampled_indices(const std::vector<const Mlp*>& nets, Rng* rng) {
    std::vector<int> out;
    for (const Mlp* m : nets)
        for (int l = 0; l < m->layer_count(); ++l) {
            const MlpLayer& L = m->layer(l);
            for (int k = 0; k < 4; ++k) out.push_back(L.weight + int(rng->below(uint64_t(L.in * L.out))));
            for (int k = 0; k < 2; ++k) out.push_back(L.bias + int(rng->below(uint64_t(L.out))));
        }
    return out;
}

// the gradient's two parts that actor_loss reports: L_dm's alone is the whole gradient of a
// manager with the same actor and eta = psi = 0; the rest is what eta and psi added to it
void check_gradient_parts(const HidiManager& m, const TrainConfig& config, const float* x, const float* sub,
                          int B, const HidiActorDraws& draws, const HidiActorLoss& got,
                          const std::vector<float>& grads) {
    double total = 0.0;
    for (float g : grads) total += double(g) * g;
    total = std::sqrt(total);
    if (!m.variant().diffusion) {
        CHECK(got.dm_grad_norm == 0.0);
        CHECK_NEAR(got.policy_grad_norm, total, 1e-9 * total);
        return;
    }
    TrainConfig dm_only = config;
    dm_only.hidi.eta = 0.0;
    dm_only.hidi.psi = 0.0;
    Rng rng(3);
    Td3 controller = small_controller(&rng);
    HidiManager m0(small_shape(), dm_only, controller, &rng);
    const ParamStore& actor = m.actor_params();
    std::copy(actor.values(), actor.values() + actor.size(), m0.actor_params().values());
    const HidiActorLoss l0 = m0.actor_loss(x, sub, B, draws);
    const float* dm = m0.actor_params().grads();
    double dm_norm = 0.0, rest = 0.0;
    for (int i = 0; i < actor.size(); ++i) {
        dm_norm += double(dm[i]) * dm[i];
        rest += (double(grads[size_t(i)]) - dm[i]) * (double(grads[size_t(i)]) - dm[i]);
    }
    dm_norm = std::sqrt(dm_norm), rest = std::sqrt(rest);
    std::printf("  gradient parts: |L_dm| %.4f, |eta L_dpg + psi L_gp| %.4f, whole %.4f\n", got.dm_grad_norm,
                got.policy_grad_norm, total);
    CHECK(l0.dm == got.dm && l0.policy_grad_norm == 0.0);
    CHECK_NEAR(got.dm_grad_norm, dm_norm, 1e-9 * dm_norm);
    CHECK_NEAR(l0.dm_grad_norm, dm_norm, 1e-9 * dm_norm);
    CHECK(rest > 0.0);
    CHECK_NEAR(got.policy_grad_norm, rest, 1e-6 * rest);
}

void actor_loss_gradients(bool diffusion) {
    Rng rng(11);
    const HrlShape shape = small_shape();
    TrainConfig config = small_config(diffusion ? "hidi" : "hiro-gp");
    config.hidi.psi = 0.5;   // every term large enough to matter in the gradient
    config.hidi.eta = 2.0;
    Td3 controller = small_controller(&rng);
    HidiManager m(shape, config, controller, &rng);
    add_random_pairs(&m, 64, &rng);
    CHECK(m.refit_gp(&rng));

    const int B = 5;
    std::vector<float> x(size_t(B) * IN), sub(size_t(B) * G);
    for (float& v : x) v = rng.uniform(-2.0f, 2.0f);
    for (int b = 0; b < B; ++b)
        for (int d = 0; d < G; ++d) sub[size_t(b * G + d)] = rng.uniform(-kBound[d], kBound[d]);
    const std::vector<double> xd = to_double(x.data(), x.size());
    std::vector<double> x0(sub.size());
    for (int b = 0; b < B; ++b)
        for (int d = 0; d < G; ++d) x0[size_t(b * G + d)] = double(sub[size_t(b * G + d)]) / kBound[d];
    // the GP's predictive mean and variance (with the noise): constants of the loss
    std::vector<double> mu(size_t(B) * G), var(static_cast<size_t>(B));
    m.gp()->predict(xd.data(), B, mu.data(), var.data(), true);
    const std::vector<double> critic = to_double(m.critic().params().values(), size_t(m.critic().params().size()));
    std::vector<double> p = to_double(m.actor_params().values(), size_t(m.actor_params().size()));

    // the draws: chain noises leaving every clamp input clear of its kink
    std::vector<int> steps(static_cast<size_t>(B));
    for (int& s : steps) s = int(rng.below(uint64_t(config.hidi.diffusion_steps)));
    std::vector<float> eps(size_t(B) * G), chain(size_t(config.hidi.diffusion_steps) * B * G);
    for (float& v : eps) v = rng.normal();
    std::vector<double> chain_d;
    for (int attempt = 0;; ++attempt) {
        CHECK(attempt < 20);
        for (float& v : chain) v = rng.normal();
        chain_d = to_double(chain.data(), chain.size());
        RefChainStats st;
        if (diffusion) ref_chain(m.denoiser(), m.schedule(), p, xd, chain_d, B, &st);
        if (!diffusion || st.margin > 1e-3) break;
    }
    const std::vector<double> eps_d = to_double(eps.data(), eps.size());

    // g0 (B x G) of the reference actor at parameters p
    const auto ref_g0 = [&]() {
        std::vector<double> unit = diffusion ? ref_chain(m.denoiser(), m.schedule(), p, xd, chain_d, B, nullptr)
                                             : ref_mlp_forward(m.policy(), p, xd, B);
        for (int b = 0; b < B; ++b)
            for (int d = 0; d < G; ++d) unit[size_t(b * G + d)] *= kBound[d];
        return unit;
    };
    const std::vector<const Mlp*> nets =
        diffusion ? std::vector<const Mlp*>{&m.denoiser().time_mlp(), &m.denoiser().trunk()}
                  : std::vector<const Mlp*>{&m.policy()};
    const std::vector<int> indices = sampled_indices(nets, &rng);
    for (int swap = 0; swap < (diffusion ? 2 : 1); ++swap) {
        HidiActorDraws draws;
        draws.steps = steps.data();
        draws.eps = eps.data();
        draws.chain = chain.data();
        draws.swap = swap == 1;
        const HidiActorLoss got = m.actor_loss(x.data(), sub.data(), B, draws);
        CHECK(got.used_gp && got.gp > 0.0);
        const std::vector<float> grads(m.actor_params().grads(), m.actor_params().grads() + m.actor_params().size());
        // the normaliser mean |Qb| at the current parameters, held constant
        const Mlp& qa = draws.swap ? m.critic().q2() : m.critic().q1();
        const Mlp& qb = draws.swap ? m.critic().q1() : m.critic().q2();
        const std::vector<double> g0 = ref_g0();
        std::vector<double> qb_abs = ref_q(qb, critic, xd, g0, B);
        for (double& v : qb_abs) v = std::fabs(v);
        const double normaliser = mean_of(qb_abs);
        const auto loss = [&]() {
            const std::vector<double> g = ref_g0();
            const double q = mean_of(ref_q(diffusion ? qa : m.critic().q1(), critic, xd, g, B));
            const double gp = config.hidi.psi * ref_gp_loss(g, mu, var, B);
            if (!diffusion) return -q + gp;
            const double dm = ref_noise_loss(m.denoiser(), m.schedule(), p, x0, xd, steps.data(), eps_d, B);
            return dm + gp + config.hidi.eta * (-q / normaliser);
        };
        const double want = loss();
        std::printf("%s swap %d: L = %.6f (L_dm %.4f, L_dpg %.4f, L_gp %.4f), reference %.6f\n",
                    diffusion ? "hidi" : "hiro-gp", swap, got.total, got.dm, got.dpg, got.gp, want);
        CHECK_NEAR(got.total, want, 2e-5 * (1.0 + std::fabs(want)));
        double worst = 0.0;
        int nonzero = 0;
        for (int i : indices) {
            const double fd = central_difference(&p[size_t(i)], 1e-6, loss);
            worst = std::fmax(worst, std::fabs(grads[size_t(i)] - fd) / (1.0 + std::fabs(fd)));
            nonzero += fd != 0.0;
            CHECK_NEAR(grads[size_t(i)], fd, 5e-6 * (1.0 + std::fabs(fd)));
        }
        CHECK(nonzero > int(indices.size()) / 2);
        std::printf("  %zu parameters by central differences: worst relative error %.2e\n", indices.size(), worst);
        check_gradient_parts(m, config, x.data(), sub.data(), B, draws, got, grads);
    }
}

// ---- (3) the selection rule

bool same_subgoal(const float* a, const float* b) { return a[0] == b[0] && a[1] == b[1]; }

// the GP mean at input, clipped to the bounds
void gp_mean(HidiManager* m, const float* input, float* out) {
    double xd[IN], mean[G], var[1];
    for (int k = 0; k < IN; ++k) xd[k] = input[k];
    m->gp()->predict(xd, 1, mean, var, true);
    for (int d = 0; d < G; ++d) out[d] = std::fmax(-kBound[d], std::fmin(kBound[d], float(mean[d])));
}

// how many of n evaluation decisions at random inputs are the GP mean
int gp_mean_count(HidiManager* m, int n, Rng* rng) {
    int count = 0;
    float input[IN], sub[G], mu[G];
    for (int i = 0; i < n; ++i) {
        for (float& v : input) v = rng->uniform(-2.0f, 2.0f);
        m->propose(input, /*explore=*/false, rng, sub);
        gp_mean(m, input, mu);
        count += same_subgoal(sub, mu);
        for (int d = 0; d < G; ++d) CHECK(std::fabs(sub[d]) <= kBound[d]);
    }
    return count;
}

std::unique_ptr<HidiManager> fitted_manager(const std::string& method, double epsilon, bool eval_selection,
                                            Rng* rng) {
    const HrlShape shape = small_shape();
    TrainConfig config = small_config(method);
    config.hidi.epsilon = epsilon;
    config.hidi.eval_selection = eval_selection;
    Td3 controller = small_controller(rng);
    auto m = std::make_unique<HidiManager>(shape, config, controller, rng);
    add_random_pairs(m.get(), 64, rng);
    return m;
}

void selection_rule() {
    Rng rng(5);
    // epsilon 1: not before the first fit, then always the GP mean at evaluation
    {
        auto m = fitted_manager("hidi", 1.0, true, &rng);
        float input[IN] = {0.1f, -0.2f, 0.3f, 0.4f, 1.0f, -1.0f}, a[G], b[G];
        m->propose(input, false, &rng, a);
        m->propose(input, false, &rng, b);
        CHECK(!same_subgoal(a, b));   // two diffusion samples
        CHECK(m->refit_gp(&rng));
        CHECK(gp_mean_count(m.get(), 200, &rng) == 200);
        // while exploring: the GP mean plus noise, clipped
        int near = 0;
        for (int i = 0; i < 200; ++i) {
            m->propose(input, true, &rng, a);
            gp_mean(m.get(), input, b);
            near += std::fabs(a[0] - b[0]) < 4 * 0.5f && std::fabs(a[1] - b[1]) < 4 * 0.5f;
        }
        CHECK(near >= 195);
    }
    // epsilon 1 with eval-selection off: never at evaluation
    {
        auto m = fitted_manager("hidi", 1.0, false, &rng);
        CHECK(m->refit_gp(&rng));
        CHECK(gp_mean_count(m.get(), 200, &rng) == 0);
    }
    // epsilon 0: never
    {
        auto m = fitted_manager("hidi", 0.0, true, &rng);
        CHECK(m->refit_gp(&rng));
        CHECK(gp_mean_count(m.get(), 200, &rng) == 0);
    }
    // epsilon 0.1: binomial(2000, 0.1), mean 200, sd 13.4; accept within 4.5 sd
    {
        auto m = fitted_manager("hidi", 0.1, true, &rng);
        CHECK(m->refit_gp(&rng));
        const int count = gp_mean_count(m.get(), 2000, &rng);
        std::printf("epsilon 0.1: the GP mean in %d of 2000 decisions\n", count);
        CHECK(count >= 140 && count <= 260);
    }
    // hidi-a has no selection; hiro-gp selects like hidi
    {
        auto m = fitted_manager("hidi-a", 1.0, true, &rng);
        CHECK(m->refit_gp(&rng));
        CHECK(gp_mean_count(m.get(), 200, &rng) == 0);
        auto h = fitted_manager("hiro-gp", 1.0, true, &rng);
        CHECK(h->refit_gp(&rng));
        CHECK(gp_mean_count(h.get(), 200, &rng) == 200);
    }
    // hidi-eps with epsilon 1: uniform in the bounds (mean 0 within 4.5 sd, variance b^2 / 3
    // within 10%), with or without a fitted GP
    {
        auto m = fitted_manager("hidi-eps", 1.0, true, &rng);
        const int n = 4000;
        double sum[G] = {0, 0}, sq[G] = {0, 0};
        float input[IN] = {0, 0, 0, 0, 0, 0}, sub[G], prev[G] = {0, 0};
        for (int i = 0; i < n; ++i) {
            if (i == n / 2) CHECK(m->refit_gp(&rng));
            m->propose(input, false, &rng, sub);
            CHECK(!same_subgoal(sub, prev));
            for (int d = 0; d < G; ++d) {
                CHECK(std::fabs(sub[d]) <= kBound[d]);
                sum[d] += sub[d];
                sq[d] += double(sub[d]) * sub[d];
                prev[d] = sub[d];
            }
        }
        for (int d = 0; d < G; ++d) {
            const double b = kBound[d], mean = sum[d] / n, v = sq[d] / n - mean * mean;
            CHECK(std::fabs(mean) <= 4.5 * b / std::sqrt(3.0 * n));
            CHECK(std::fabs(v / (b * b / 3.0) - 1.0) < 0.1);
        }
    }
}

// ---- (4) the EMA schedule

bool same_values(const ParamStore& a, const ParamStore& b) {
    for (int i = 0; i < a.size(); ++i)
        if (a.values()[i] != b.values()[i]) return false;
    return true;
}

void ema_schedule() {
    Rng rng(8);
    TrainConfig config = small_config("hidi");
    config.hidi.ema_start = 12;
    config.hidi.ema_every = 5;
    config.hidi.ema_decay = 0.9;
    Td3 controller = small_controller(&rng);
    HidiManager m(small_shape(), config, controller, &rng);
    const ParamStore initial = m.actor_params();
    CHECK(same_values(m.target_params(), initial));
    const int B = 8;
    std::vector<float> x(size_t(B) * IN), sub(size_t(B) * G);
    for (float& v : x) v = rng.uniform(-2.0f, 2.0f);
    for (int k = 0; k < B * G; ++k) sub[size_t(k)] = rng.uniform(-2.0f, 2.0f);
    for (int u = 1; u <= 26; ++u) {
        const ParamStore before = m.target_params();
        m.actor_update(x.data(), sub.data(), B, &rng);
        CHECK(m.updates() == u);
        CHECK(!same_values(m.actor_params(), initial));
        const bool ema_step = u >= 12 && u % 5 == 0;   // 15, 20, 25
        if (!ema_step) {
            CHECK(same_values(m.target_params(), before));
            if (u < 15) CHECK(same_values(m.target_params(), initial));
            continue;
        }
        // target = 0.9 target + 0.1 actor
        for (int i = 0; i < before.size(); ++i) {
            const double want = 0.9 * double(before.values()[i]) + 0.1 * double(m.actor_params().values()[i]);
            CHECK_NEAR(m.target_params().values()[i], want, 1e-6 * (1.0 + std::fabs(want)));
        }
        CHECK(!same_values(m.target_params(), before));
    }
    CHECK(m.ema_updates() == 3);
}

// ---- (5) a failed refit

void failed_refit() {
    Rng rng(9);
    auto m = fitted_manager("hidi", 0.5, true, &rng);
    HighStats stats;
    m->after_env_step(10, &rng, &stats);   // a multiple of gp-refit-every: fits
    CHECK(stats.gp_fits == 1 && stats.gp_fit_failures == 0 && m->gp()->fitted());
    m->after_env_step(11, &rng, &stats);   // not on the schedule
    CHECK(stats.gp_fits == 1 && m->gp_fits() == 1);
    // three queries before the failure
    std::vector<double> q(3 * IN), mean_before(3 * G), var_before(3), mean_after(3 * G), var_after(3);
    for (double& v : q) v = rng.uniform(-2.0f, 2.0f);
    m->gp()->predict(q.data(), 3, mean_before.data(), var_before.data(), true);
    // pairs with a NaN input make the next fit fail
    float x[IN], g[G];
    random_pair(&rng, x, g);
    x[2] = std::numeric_limits<float>::quiet_NaN();
    m->add_gp_pairs(x, g, 1);
    m->after_env_step(20, &rng, &stats);
    CHECK(stats.gp_fits == 1 && stats.gp_fit_failures == 1);
    CHECK(m->gp_fit_failures() == 1 && !m->gp_error().empty());
    std::printf("failed refit: %s\n", m->gp_error().c_str());
    m->gp()->predict(q.data(), 3, mean_after.data(), var_after.data(), true);
    CHECK(mean_after == mean_before && var_after == var_before);
    // training continues on the previous posterior
    const auto buffer = random_buffer(30, &rng);
    Rng lo(1);
    Td3 controller = small_controller(&lo);
    const HighStats st = m->train(*buffer, controller, 3, &rng);
    CHECK(st.iterations == 3 && std::isfinite(st.critic_loss) && std::isfinite(st.actor_loss));
    float input[IN] = {0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f}, sub[G];
    m->propose(input, true, &rng, sub);
    CHECK(std::isfinite(sub[0]) && std::isfinite(sub[1]));
    // once the NaN pair has left the ring, fits succeed again
    add_random_pairs(m.get(), 64, &rng);
    m->after_env_step(30, &rng, &stats);
    CHECK(stats.gp_fits == 2 && stats.gp_fit_failures == 1);
    m->gp()->predict(q.data(), 3, mean_after.data(), var_after.data(), true);
    CHECK(mean_after != mean_before);
}

// ---- (6) hiro-gp against hiro, checkpoints, allocation

void hiro_gp_is_hiro_before_its_fit() {
    Rng data(2);
    const auto buffer = random_buffer(40, &data);
    const HrlShape shape = small_shape();
    Rng lo(1);
    Td3 controller = small_controller(&lo);
    Rng init_a(3), init_b(3);
    HiroManager hiro(shape, small_config("hiro"), controller, &init_a);
    HidiManager hiro_gp(shape, small_config("hiro-gp"), controller, &init_b);
    Rng run_a(4), run_b(4);
    const HighStats a = hiro.train(*buffer, controller, 3, &run_a);
    const HighStats b = hiro_gp.train(*buffer, controller, 3, &run_b);
    CHECK(a.critic_loss == b.critic_loss && a.mean_q == b.mean_q && a.relabeled_changed == b.relabeled_changed);
    float input[IN] = {0.3f, -0.3f, 1.0f, 0.0f, -1.0f, 2.0f}, ga[G], gb[G];
    hiro.propose(input, true, &run_a, ga);
    hiro_gp.propose(input, true, &run_b, gb);
    CHECK(same_subgoal(ga, gb));
    CHECK(run_a.next_u64() == run_b.next_u64());
    // every entry HiroManager writes, hiro-gp writes with the same bytes
    TensorFileWriter wa, wb;
    hiro.save(&wa, "high");
    hiro_gp.save(&wb, "high");
    TensorFile fa, fb;
    std::string err;
    const std::vector<uint8_t> ba = wa.serialize(), bb = wb.serialize();
    CHECK(fa.parse(ba.data(), ba.size(), &err) && fb.parse(bb.data(), bb.size(), &err));
    for (const TensorEntry& e : fa.entries()) {
        const TensorEntry* other = fb.find(e.name);
        CHECK(other != nullptr && other->bytes == e.bytes);
    }
    CHECK(fa.entries().size() >= 5);
}

void checkpoints_and_allocation() {
    for (const std::string method : {"hidi", "hiro-gp", "hidi-b"}) {
        Rng data(6);
        const auto buffer = random_buffer(40, &data);
        const HrlShape shape = small_shape();
        Rng lo(1);
        Td3 controller = small_controller(&lo);
        Rng init(7), rng(8);
        HidiManager m(shape, small_config(method), controller, &init);
        HighStats stats;
        // gp-data 64 pairs after 8 iterations of 8 rows; a refit at step 10
        m.train(*buffer, controller, 8, &rng);
        m.after_env_step(10, &rng, &stats);
        CHECK(stats.gp_fits == (method == "hidi-b" ? 0 : 1));
        m.train(*buffer, controller, 2, &rng);   // EMA steps at updates 4, 6, 8, 10
        CHECK(m.updates() == 10 && m.ema_updates() == (method == "hiro-gp" ? 0 : 4));

        // nothing allocated by decisions, updates and refits
        float input[IN] = {0.3f, -0.3f, 1.0f, 0.0f, -1.0f, 2.0f}, sub[G];
        const long before = allocation_count();
        m.train(*buffer, controller, 2, &rng);
        for (int i = 0; i < 20; ++i) m.propose(input, i % 2 == 0, &rng, sub);
        m.after_env_step(11, &rng, &stats);
        m.after_env_step(20, &rng, &stats);
        CHECK(allocation_count() == before);

        // a loaded copy continues bit for bit
        const std::vector<uint8_t> bytes = checkpoint_bytes(m);
        TensorFile f;
        std::string err;
        CHECK(f.parse(bytes.data(), bytes.size(), &err));
        Rng other_init(99);
        HidiManager restored(shape, small_config(method), controller, &other_init);
        CHECK(checkpoint_bytes(restored) != bytes);
        {
            // a fresh manager's checkpoint (no GP data yet) loads too
            const std::vector<uint8_t> fresh = checkpoint_bytes(restored);
            TensorFile ff;
            CHECK(ff.parse(fresh.data(), fresh.size(), &err));
            Rng r3(4);
            HidiManager again(shape, small_config(method), controller, &r3);
            CHECK(again.load(ff, "high", &err));
            CHECK(checkpoint_bytes(again) == fresh);
        }
        CHECK(restored.load(f, "high", &err));
        CHECK(checkpoint_bytes(restored) == bytes);
        Rng rng_copy = rng;
        for (HidiManager* p : {&m, &restored}) {
            Rng& r = p == &m ? rng : rng_copy;
            p->train(*buffer, controller, 3, &r);
            p->after_env_step(30, &r, &stats);
            p->propose(input, true, &r, sub);
        }
        CHECK(checkpoint_bytes(restored) == checkpoint_bytes(m));
        CHECK(rng.next_u64() == rng_copy.next_u64());

        // another variant's (no GP entries, or another actor) or another size's checkpoint is
        // refused, changing nothing
        const std::string other_method = method == "hidi-b" ? "hiro-gp" : "hidi-b";
        Rng r2(5);
        HidiManager other(shape, small_config(other_method), controller, &r2);
        TrainConfig wide = small_config(method);
        wide.hidi.diffusion_hidden = 20;
        wide.high.hidden = 20;
        HidiManager wider(shape, wide, controller, &r2);
        for (const HidiManager* src : {&other, &wider}) {
            const std::vector<uint8_t> other_bytes = checkpoint_bytes(*src);
            TensorFile g;
            CHECK(g.parse(other_bytes.data(), other_bytes.size(), &err));
            const std::vector<uint8_t> kept = checkpoint_bytes(restored);
            err.clear();
            CHECK(!restored.load(g, "high", &err) && !err.empty());
            CHECK(checkpoint_bytes(restored) == kept);
        }
        std::printf("%s: checkpoint %zu bytes, continues bit for bit\n", method.c_str(), bytes.size());
    }
}

// ---- (7) decisions run on a packed copy of the actor, refreshed whenever the actor changes

// the evaluation decision of m (hidi-b: always the actor's subgoal) for input equals a chain
// sampled on the actor's current parameters, times the bounds, for the first seeds whose
// sample is inside the bounds (a clipped one would not tell other parameters apart)
void check_decision(HidiManager* m, const float* input) {
    const HidiManager& cm = *m;
    DdpmSampler reference(cm.denoiser(), cm.schedule(), 1, SamplerMode::acting);
    int inside = 0;
    for (uint64_t seed = 1; seed <= 400 && inside < 3; ++seed) {
        Rng r1(seed), r2(seed);
        float sub[G], unit[G];
        reference.sample(cm.actor_params().values(), input, 1, &r2, unit);
        if (std::fabs(unit[0]) == 1.0f || std::fabs(unit[1]) == 1.0f) continue;
        ++inside;
        m->propose(input, /*explore=*/false, &r1, sub);
        for (int d = 0; d < G; ++d) CHECK(sub[d] == unit[d] * kBound[d]);
    }
    CHECK(inside == 3);
}

void decisions_follow_the_actor() {
    Rng data(3);
    const auto buffer = random_buffer(40, &data);
    Rng lo(1);
    Td3 controller = small_controller(&lo);
    Rng init(7), rng(8);
    HidiManager m(small_shape(), small_config("hidi-b"), controller, &init);
    const float input[IN] = {0.5f, -1.0f, 0.25f, 2.0f, -0.5f, 1.5f};
    check_decision(&m, input);
    // after updates
    m.train(*buffer, controller, 2, &rng);
    check_decision(&m, input);
    // after a write through actor_params()
    ParamStore& params = m.actor_params();
    for (int i = 0; i < params.size(); ++i) params.values()[i] *= 0.5f;
    check_decision(&m, input);
    // a load of another manager's checkpoint, at the same update count
    Rng other_init(9), other_rng(10);
    HidiManager other(small_shape(), small_config("hidi-b"), controller, &other_init);
    other.train(*buffer, controller, 2, &other_rng);
    const std::vector<uint8_t> bytes = checkpoint_bytes(other);
    TensorFile f;
    std::string err;
    CHECK(f.parse(bytes.data(), bytes.size(), &err));
    CHECK(m.load(f, "high", &err) && m.updates() == other.updates());
    check_decision(&m, input);
    float loaded[G], from_other[G];
    Rng c(5), d(5);
    m.propose(input, false, &c, loaded);
    other.propose(input, false, &d, from_other);
    CHECK(loaded[0] == from_other[0] && loaded[1] == from_other[1]);
    std::printf("decisions follow the actor through updates, writes and loads\n");
}

}  // namespace

int main() {
    loss_terms();
    actor_loss_gradients(true);
    actor_loss_gradients(false);
    selection_rule();
    ema_schedule();
    failed_refit();
    hiro_gp_is_hiro_before_its_fit();
    checkpoints_and_allocation();
    decisions_follow_the_actor();
    std::printf("hidi ok\n");
    return 0;
}
