// Td3 and TwinCritic:
// (1) a tiny case (input 1, action 1, hidden 2, batch 2, known weights, given noise) against an
//     independent double-precision computation written out here: target actions, Q values,
//     dQ2/da, the stats, every gradient, every parameter after the Adam steps, the polyak
//     targets;
// (2) full size (32 -> 300 -> 300 -> 8, bound 30, batch 128) against three updates computed once
//     by PyTorch (tests/data/make_td3_golden.py wrote tests/data/td3_golden.bin);
// (1) and (2) run with every GEMM kernel family the CPU supports;
// (3) determinism, no allocation in update / act / the critic pieces (this binary counts
//     operator new, tests/alloc_counter.h), a checkpoint that continues bit for bit, and a mismatched checkpoint that
//     is refused with a message, changing nothing;
// (4) the same bits on one and on two OpenMP threads, with the default family and with the
//     opt-in amx_bf16x3 one where the CPU has it.


#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <string>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "core/gemm.h"
#include "core/rng.h"
#include "core/tensor_file.h"
#include "rl/td3.h"
#include "tests/alloc_counter.h"
#include "tests/check.h"


namespace {

// ---- an independent double MLP on one row: layers W (out x in) then b, ReLU between layers,
// no output activation (the caller applies tanh x bound)

struct RefMlp {
    std::vector<int> sizes;
    std::vector<double> p;   // parameters in the layout above
};

// acts[0] = x, acts[l + 1] = the output of layer l (after ReLU except for the last layer)
std::vector<std::vector<double>> ref_forward(const RefMlp& net, const std::vector<double>& x) {
    std::vector<std::vector<double>> acts = {x};
    size_t off = 0;
    for (size_t l = 0; l + 1 < net.sizes.size(); ++l) {
        const int in = net.sizes[l], out = net.sizes[l + 1];
        std::vector<double> y(static_cast<size_t>(out));
        for (int o = 0; o < out; ++o) {
            double z = net.p[off + size_t(out * in + o)];
            for (int i = 0; i < in; ++i) z += net.p[off + size_t(o * in + i)] * acts.back()[size_t(i)];
            const bool last = l + 2 == net.sizes.size();
            y[size_t(o)] = last || z > 0.0 ? z : 0.0;
        }
        off += size_t(out * in + out);
        acts.push_back(y);
    }
    return acts;
}

// from d(output), adds the parameter gradients into grad and returns d(input)
std::vector<double> ref_backward(const RefMlp& net, const std::vector<std::vector<double>>& acts,
                                 std::vector<double> dy, std::vector<double>* grad) {
    std::vector<size_t> offs;
    size_t off = 0;
    for (size_t l = 0; l + 1 < net.sizes.size(); ++l) {
        offs.push_back(off);
        off += size_t(net.sizes[l + 1] * net.sizes[l] + net.sizes[l + 1]);
    }
    for (int l = int(net.sizes.size()) - 2; l >= 0; --l) {
        const int in = net.sizes[size_t(l)], out = net.sizes[size_t(l) + 1];
        const bool last = l + 2 == int(net.sizes.size());
        // through the ReLU: zero where the output was not positive
        if (!last)
            for (int o = 0; o < out; ++o)
                if (!(acts[size_t(l) + 1][size_t(o)] > 0.0)) dy[size_t(o)] = 0.0;
        std::vector<double> dx(size_t(in), 0.0);
        for (int o = 0; o < out; ++o) {
            for (int i = 0; i < in; ++i) {
                (*grad)[offs[size_t(l)] + size_t(o * in + i)] += dy[size_t(o)] * acts[size_t(l)][size_t(i)];
                dx[size_t(i)] += net.p[offs[size_t(l)] + size_t(o * in + i)] * dy[size_t(o)];
            }
            (*grad)[offs[size_t(l)] + size_t(out * in + o)] += dy[size_t(o)];
        }
        dy = dx;
    }
    return dy;
}

// one torch.optim.Adam step t on p from g (weight decay added to g first)
void ref_adam(std::vector<double>* p, const std::vector<double>& g, std::vector<double>* m,
              std::vector<double>* v, int t, double lr, double wd) {
    const double b1 = 0.9, b2 = 0.999, eps = 1e-8;
    for (size_t i = 0; i < p->size(); ++i) {
        const double gi = g[i] + wd * (*p)[i];
        (*m)[i] = b1 * (*m)[i] + (1 - b1) * gi;
        (*v)[i] = b2 * (*v)[i] + (1 - b2) * gi * gi;
        const double m_hat = (*m)[i] / (1 - std::pow(b1, t));
        const double v_hat = (*v)[i] / (1 - std::pow(b2, t));
        (*p)[i] -= lr * m_hat / (std::sqrt(v_hat) + eps);
    }
}

std::vector<double> slice(const std::vector<double>& v, size_t begin, size_t count) {
    return std::vector<double>(v.begin() + long(begin), v.begin() + long(begin + count));
}

void check_values(const float* got, const std::vector<double>& want, double tol, const char* what) {
    for (size_t i = 0; i < want.size(); ++i) {
        if (!(std::fabs(got[i] - want[i]) <= tol * (1.0 + std::fabs(want[i])))) {
            std::fprintf(stderr, "%s[%zu]: got %.9g, want %.9g\n", what, i, double(got[i]), want[i]);
            CHECK(false);
        }
    }
}

// ---- (1) the tiny case

void tiny_case() {
    Td3Config cfg;
    cfg.input_dim = 1;
    cfg.action_dim = 1;
    cfg.action_bound = {2.0f};
    cfg.hidden = 2;
    cfg.gamma = 0.9f;
    cfg.tau = 0.1f;
    cfg.policy_noise = 0.2f;
    cfg.noise_clip = 0.5f;
    cfg.actor_lr = 0.01f;
    cfg.critic_lr = 0.02f;
    cfg.critic_weight_decay = 0.1f;
    cfg.max_batch = 2;
    Rng rng(5);
    Td3 td3(cfg, &rng);

    // known weights: actor 1 -> 2 -> 2 -> 1, critics 2 -> 2 -> 2 -> 1 (Q1 then Q2); targets
    // 0.9 p + 0.05 so that they differ from the trained networks
    const std::vector<float> actor = {0.8f, -0.6f, 0.1f, 0.2f,                  // W0, b0
                                      0.5f, -0.4f, 0.3f, 0.9f, 0.05f, -0.1f,    // W1, b1
                                      0.7f, -0.5f, 0.02f};                      // W2, b2
    const std::vector<float> critic = {0.4f, 0.3f, -0.5f, 0.2f, 0.1f, -0.2f,    // Q1
                                       0.6f, -0.3f, 0.2f, 0.8f, 0.0f, 0.1f,
                                       1.2f, -0.7f, 0.3f,
                                       -0.3f, 0.5f, 0.6f, 0.1f, 0.2f, 0.0f,     // Q2
                                       0.9f, 0.1f, -0.4f, 0.5f, -0.1f, 0.2f,
                                       0.8f, 0.6f, -0.2f};
    CHECK(td3.actor_params().size() == int(actor.size()));
    CHECK(td3.critic().params().size() == int(critic.size()));
    std::vector<float> actor_t(actor.size()), critic_t(critic.size());
    for (size_t i = 0; i < actor.size(); ++i) actor_t[i] = 0.9f * actor[i] + 0.05f;
    for (size_t i = 0; i < critic.size(); ++i) critic_t[i] = 0.9f * critic[i] + 0.05f;
    std::copy(actor.begin(), actor.end(), td3.actor_params().values());
    std::copy(actor_t.begin(), actor_t.end(), td3.actor_target_params().values());
    std::copy(critic.begin(), critic.end(), td3.critic().params().values());
    std::copy(critic_t.begin(), critic_t.end(), td3.critic().target_params().values());

    const float x[2] = {0.5f, -1.0f}, a[2] = {1.5f, -0.7f}, r[2] = {1.0f, -2.0f};
    const float x2[2] = {0.8f, -0.3f}, done[2] = {0.0f, 1.0f};
    const float z[2] = {3.0f, -1.0f};   // 0.2 z = 0.6 is clipped to 0.5; -0.2 is not

    // the reference, in double from the same float values
    const double bound = 2.0, gamma = double(cfg.gamma), tau = double(cfg.tau);
    RefMlp ra{{1, 2, 2, 1}, std::vector<double>(actor.begin(), actor.end())};
    RefMlp rat{{1, 2, 2, 1}, std::vector<double>(actor_t.begin(), actor_t.end())};
    std::vector<double> cp(critic.begin(), critic.end()), ctp(critic_t.begin(), critic_t.end());
    auto q_net = [](const std::vector<double>& p, int k) {
        return RefMlp{{2, 2, 2, 1}, slice(p, size_t(15 * k), 15)};
    };

    double a2[2], y[2], q1[2], q2[2], dq2_da[2];
    for (int b = 0; b < 2; ++b) {
        const double noise = std::min(0.5, std::max(-0.5, 0.2 * double(z[b])));
        const double pi_t = bound * std::tanh(ref_forward(rat, {x2[b]}).back()[0]);
        a2[b] = std::min(bound, std::max(-bound, pi_t + noise));
        const double q1t = ref_forward(q_net(ctp, 0), {x2[b], a2[b]}).back()[0];
        const double q2t = ref_forward(q_net(ctp, 1), {x2[b], a2[b]}).back()[0];
        y[b] = r[b] + gamma * (1.0 - done[b]) * std::min(q1t, q2t);
        q1[b] = ref_forward(q_net(cp, 0), {x[b], a[b]}).back()[0];
        const auto acts2 = ref_forward(q_net(cp, 1), {x[b], a[b]});
        q2[b] = acts2.back()[0];
        std::vector<double> unused(15, 0.0);
        dq2_da[b] = ref_backward(q_net(cp, 1), acts2, {1.0}, &unused)[1];
    }
    // Huber (delta 1, mean over the batch) of both critics and its gradient
    double critic_loss = 0.0;
    std::vector<double> critic_grad(30, 0.0);
    int linear_branch = 0, quadratic_branch = 0;
    for (int k = 0; k < 2; ++k)
        for (int b = 0; b < 2; ++b) {
            const double d = (k == 0 ? q1[b] : q2[b]) - y[b];
            const bool quad = std::fabs(d) < 1.0;
            (quad ? quadratic_branch : linear_branch) += 1;
            critic_loss += (quad ? 0.5 * d * d : std::fabs(d) - 0.5) / 2.0;
            const double dq = (quad ? d : (d > 0 ? 1.0 : -1.0)) / 2.0;
            std::vector<double> g(15, 0.0);
            const RefMlp net = q_net(cp, k);
            ref_backward(net, ref_forward(net, {x[b], a[b]}), {dq}, &g);
            for (int i = 0; i < 15; ++i) critic_grad[size_t(15 * k + i)] += g[size_t(i)];
        }
    CHECK(linear_branch > 0 && quadratic_branch > 0);   // both branches of the Huber loss
    std::vector<double> cm(30, 0.0), cv(30, 0.0);
    std::vector<double> critic_after = cp;
    ref_adam(&critic_after, critic_grad, &cm, &cv, 1, double(cfg.critic_lr),
             double(cfg.critic_weight_decay));
    // actor: -mean Q1(x, pi(x)) through the updated Q1, then tanh x bound
    double actor_loss = 0.0;
    std::vector<double> actor_grad(13, 0.0);
    for (int b = 0; b < 2; ++b) {
        const auto acts = ref_forward(ra, {x[b]});
        const double t = std::tanh(acts.back()[0]);
        const RefMlp q1_new = q_net(critic_after, 0);
        const auto qa = ref_forward(q1_new, {x[b], bound * t});
        actor_loss -= qa.back()[0] / 2.0;
        std::vector<double> unused(15, 0.0);
        const double da = ref_backward(q1_new, qa, {-1.0 / 2.0}, &unused)[1];
        ref_backward(ra, acts, {da * bound * (1.0 - t * t)}, &actor_grad);
    }
    std::vector<double> am(13, 0.0), av(13, 0.0);
    std::vector<double> actor_after = ra.p;
    ref_adam(&actor_after, actor_grad, &am, &av, 1, double(cfg.actor_lr), 0.0);
    std::vector<double> actor_t_after(13), critic_t_after(30);
    for (size_t i = 0; i < 13; ++i) actor_t_after[i] = (1 - tau) * rat.p[i] + tau * actor_after[i];
    for (size_t i = 0; i < 30; ++i) critic_t_after[i] = (1 - tau) * ctp[i] + tau * critic_after[i];

    // the pieces before the update: target actions, Q values, dQ2/da
    const double tol = 2e-6;
    float got[2], got2[2], dq[2] = {1.0f, 1.0f};
    td3.target_action(x2, z, 2, got);
    check_values(got, {a2[0], a2[1]}, tol, "target action");
    td3.critic().q_values(x, a, 2, got, got2);
    check_values(got, {q1[0], q1[1]}, tol, "Q1");
    check_values(got2, {q2[0], q2[1]}, tol, "Q2");
    td3.critic().action_gradient(1, dq, got);
    check_values(got, {dq2_da[0], dq2_da[1]}, tol, "dQ2/da");

    // the update
    const TransitionBatch batch{x, a, r, x2, done, 2};
    const Td3Stats st = td3.update_with_noise(batch, z);
    CHECK_NEAR(st.critic_loss, critic_loss, tol * (1 + critic_loss));
    CHECK_NEAR(st.actor_loss, actor_loss, tol * (1 + std::fabs(actor_loss)));
    CHECK_NEAR(st.mean_q1, (q1[0] + q1[1]) / 2, tol);
    CHECK_NEAR(st.mean_target, (y[0] + y[1]) / 2, tol);
    check_values(td3.critic().params().grads(), critic_grad, tol, "critic gradient");
    check_values(td3.actor_params().grads(), actor_grad, tol, "actor gradient");
    check_values(td3.critic().params().values(), critic_after, tol, "critic after Adam");
    check_values(td3.actor_params().values(), actor_after, tol, "actor after Adam");
    check_values(td3.critic().target_params().values(), critic_t_after, tol, "critic target");
    check_values(td3.actor_target_params().values(), actor_t_after, tol, "actor target");
    CHECK(td3.actor_optimizer().step_count == 1 && td3.critic().optimizer().step_count == 1);
}

// ---- (2) against PyTorch

// the generator of make_td3_golden.py: a 64-bit LCG, 24 bits mapped to [-1, 1) times scale
struct Lcg {
    uint64_t state;
    void fill(float* out, size_t n, float scale) {
        for (size_t i = 0; i < n; ++i) {
            state = state * 6364136223846793005ull + 1442695040888963407ull;
            const float u = float(int64_t(state >> 40) - (int64_t(1) << 23)) * 0x1.0p-23f;
            out[i] = u * scale;
        }
    }
};

// every layer of net (W then b, torch's order and scale) from the generator
void lcg_init(const Mlp& net, float* params, Lcg* gen) {
    for (int l = 0; l < net.layer_count(); ++l) {
        const MlpLayer& L = net.layer(l);
        const float scale = float(1.0 / std::sqrt(double(L.in)));
        gen->fill(params + L.weight, size_t(L.out) * size_t(L.in), scale);
        gen->fill(params + L.bias, size_t(L.out), scale);
    }
}

std::string data_path(const char* name) {
    // the tests run from the repository root (tests/run_all.sh) or from anywhere with the
    // binary in bin/tests
    for (const char* dir : {"tests/data/", "../../tests/data/"}) {
        const std::string p = std::string(dir) + name;
        if (FILE* f = std::fopen(p.c_str(), "rb")) {
            std::fclose(f);
            return p;
        }
    }
    return std::string("tests/data/") + name;
}

// The tolerances. Both sides compute in float32 with different summation orders, so gradients
// agree to float rounding of sums over 128 rows and 300 units: about 1e-6 of the network's
// largest gradient (measured: 2e-7 of 0.6); 2e-5 of it leaves margin for other kernels (a
// gradient that is itself a cancelling sum has an error of that absolute size).
// Adam's first steps move each parameter by about lr * m / sqrt(v), close to lr * sign(grad):
// wherever |grad| is far above its rounding error both sides move by the same amount to a few
// ulps, so parameters agree to 1e-6 absolute (measured: under 1e-7). Where the gradient is
// within rounding of zero (below 1e-3 of the largest, in any update so far) the sign may flip
// and the step differs by up to 2 lr per update. Such entries are counted: they must be under
// 1% of the compared ones and no further off than 2 lr per update so far; the targets move by
// tau times that.
struct GoldenCompare {
    int compared = 0, flips = 0;
};

// got_all: the whole store; want: its subsample; tiny (per subsample entry): whether the
// gradient of this entry was within rounding of zero in any update so far
void compare_subsample(const float* got_all, const std::vector<float>& want,
                       const std::vector<bool>& tiny, int stride, double max_flip,
                       GoldenCompare* out, const char* what) {
    for (size_t i = 0; i < want.size(); ++i) {
        const double g = got_all[i * size_t(stride)], w = want[i];
        const double err = std::fabs(g - w);
        out->compared += 1;
        if (err <= 1e-6 + 1e-6 * std::fabs(w)) continue;
        if (!(err <= max_flip) || !tiny[i]) {
            std::fprintf(stderr, "%s[%zu]: got %.9g, want %.9g (tiny gradient so far: %d)\n", what,
                         i * size_t(stride), g, w, int(tiny[i]));
            CHECK(false);
        }
        out->flips += 1;
    }
}

// marks the entries of grad below 1e-3 of its largest magnitude
void mark_tiny(const std::vector<float>& grad, std::vector<bool>* tiny) {
    double scale = 0.0;
    for (float g : grad) scale = std::max(scale, double(std::fabs(g)));
    tiny->resize(grad.size(), false);
    for (size_t i = 0; i < grad.size(); ++i)
        if (std::fabs(grad[i]) < 1e-3 * scale) (*tiny)[i] = true;
}

std::vector<float> read_vector(const TensorFile& f, const std::string& name) {
    const TensorEntry* e = f.find(name);
    CHECK(e && e->dtype == DType::f32 && e->shape.size() == 1);
    std::vector<float> v(size_t(e->shape[0]));
    std::string err;
    CHECK(f.read_f32(name, v.data(), {e->shape[0]}, &err));
    return v;
}

double max_abs(const std::vector<float>& v) {
    double m = 0.0;
    for (float x : v) m = std::max(m, double(std::fabs(x)));
    return m;
}

void golden_case() {
    TensorFile file;
    std::string err;
    if (!file.load(data_path("td3_golden.bin"), &err)) {
        std::fprintf(stderr, "%s\n", err.c_str());
        CHECK(false);
    }
    int64_t stride = 0;
    CHECK(file.read_i64("stride", &stride, {1}, &err) && stride > 0);

    const int IN = 32, ACT = 8, B = 128;
    Td3Config cfg;
    cfg.input_dim = IN;
    cfg.action_dim = ACT;
    cfg.action_bound.assign(ACT, 30.0f);
    cfg.gamma = 0.99f;
    Rng rng(1);
    Td3 td3(cfg, &rng);
    Lcg params{1};
    lcg_init(td3.actor(), td3.actor_params().values(), &params);
    lcg_init(td3.critic().q1(), td3.critic().params().values(), &params);
    lcg_init(td3.critic().q2(), td3.critic().params().values(), &params);
    copy_values(td3.actor_params(), &td3.actor_target_params());
    copy_values(td3.critic().params(), &td3.critic().target_params());

    std::vector<float> x(B * IN), a(B * ACT), r(B), x2(B * IN), done(B), z(B * ACT);
    Lcg data{2};
    data.fill(x.data(), x.size(), 1.0f);
    data.fill(a.data(), a.size(), 30.0f);
    data.fill(r.data(), r.size(), 3.0f);
    data.fill(x2.data(), x2.size(), 1.0f);
    for (int b = 0; b < B; ++b) done[size_t(b)] = b % 10 == 0 ? 1.0f : 0.0f;
    Lcg noise{3};
    const TransitionBatch batch{x.data(), a.data(), r.data(), x2.data(), done.data(), B};

    GoldenCompare total;
    std::vector<bool> actor_tiny, critic_tiny;
    for (int u = 0; u < 3; ++u) {
        noise.fill(z.data(), z.size(), 3.0f);
        const Td3Stats st = td3.update_with_noise(batch, z.data());
        const std::string p = "u" + std::to_string(u) + "/";
        double want[4];
        CHECK(file.read_f64(p + "stats", want, {4}, &err));
        // losses and means are sums of 128 float terms: relative 1e-5
        CHECK_NEAR(st.critic_loss, want[0], 1e-5 * (1 + std::fabs(want[0])));
        CHECK_NEAR(st.actor_loss, want[1], 1e-5 * (1 + std::fabs(want[1])));
        CHECK_NEAR(st.mean_q1, want[2], 1e-5 * (1 + std::fabs(want[2])));
        CHECK_NEAR(st.mean_target, want[3], 1e-5 * (1 + std::fabs(want[3])));

        const std::vector<float> actor_grad = read_vector(file, p + "actor_grad");
        const std::vector<float> critic_grad = read_vector(file, p + "critic_grad");
        const double actor_scale = max_abs(actor_grad), critic_scale = max_abs(critic_grad);
        for (size_t i = 0; i < actor_grad.size(); ++i)
            CHECK_NEAR(td3.actor_params().grads()[i * size_t(stride)], actor_grad[i], 2e-5 * actor_scale);
        for (size_t i = 0; i < critic_grad.size(); ++i)
            CHECK_NEAR(td3.critic().params().grads()[i * size_t(stride)], critic_grad[i], 2e-5 * critic_scale);
        mark_tiny(actor_grad, &actor_tiny);
        mark_tiny(critic_grad, &critic_tiny);

        // a sign flip moves a parameter by at most 2 lr per update so far (1% margin)
        const double actor_flip = 2.0 * 1e-4 * (u + 1) * 1.01, critic_flip = 2.0 * 1e-3 * (u + 1) * 1.01;
        GoldenCompare step;
        compare_subsample(td3.actor_params().values(), read_vector(file, p + "actor"), actor_tiny,
                          int(stride), actor_flip, &step, "actor");
        compare_subsample(td3.critic().params().values(), read_vector(file, p + "critic"),
                          critic_tiny, int(stride), critic_flip, &step, "critic");
        compare_subsample(td3.actor_target_params().values(), read_vector(file, p + "actor_target"),
                          actor_tiny, int(stride), cfg.tau * actor_flip, &step, "actor target");
        compare_subsample(td3.critic().target_params().values(),
                          read_vector(file, p + "critic_target"), critic_tiny, int(stride),
                          cfg.tau * critic_flip, &step, "critic target");
        CHECK(step.flips * 100 < step.compared);
        total.compared += step.compared;
        total.flips += step.flips;
    }
    std::printf("golden: %d values compared, %d near-zero-gradient sign flips\n", total.compared,
                total.flips);
}

// ---- (3) determinism and checkpoints

Td3Config small_config() {
    Td3Config cfg;
    cfg.input_dim = 6;
    cfg.action_dim = 3;
    cfg.action_bound = {1.0f, 2.0f, 0.5f};
    cfg.hidden = 16;
    cfg.gamma = 0.95f;
    cfg.max_batch = 8;
    return cfg;
}

struct RandomBatch {
    std::vector<float> x, a, r, x2, done;
    explicit RandomBatch(const Td3Config& cfg, Rng* rng) {
        const int B = cfg.max_batch;
        for (int i = 0; i < B * cfg.input_dim; ++i) x.push_back(rng->uniform(-1, 1));
        for (int i = 0; i < B * cfg.action_dim; ++i) a.push_back(rng->uniform(-0.5f, 0.5f));
        for (int i = 0; i < B; ++i) r.push_back(rng->uniform(-1, 1));
        for (int i = 0; i < B * cfg.input_dim; ++i) x2.push_back(rng->uniform(-1, 1));
        for (int i = 0; i < B; ++i) done.push_back(i % 3 == 0 ? 1.0f : 0.0f);
    }
    TransitionBatch view(int B) const { return {x.data(), a.data(), r.data(), x2.data(), done.data(), B}; }
};

bool same_bits(const ParamStore& p, const ParamStore& q) {
    return p.size() == q.size() && std::equal(p.values(), p.values() + p.size(), q.values());
}

bool same_state(const Td3& p, const Td3& q) {
    return same_bits(p.actor_params(), q.actor_params()) &&
           same_bits(p.actor_target_params(), q.actor_target_params()) &&
           same_bits(p.critic().params(), q.critic().params()) &&
           same_bits(p.critic().target_params(), q.critic().target_params()) &&
           p.actor_optimizer().m == q.actor_optimizer().m &&
           p.actor_optimizer().v == q.actor_optimizer().v &&
           p.critic().optimizer().m == q.critic().optimizer().m &&
           p.critic().optimizer().v == q.critic().optimizer().v &&
           p.actor_optimizer().step_count == q.actor_optimizer().step_count &&
           p.critic().optimizer().step_count == q.critic().optimizer().step_count;
}

void determinism_and_checkpoints() {
    const Td3Config cfg = small_config();
    Rng data_rng(3);
    const RandomBatch batch(cfg, &data_rng);

    // same seed, same updates: same bits (the batch may be smaller than max_batch)
    Rng init_a(7), init_b(7), noise_a(9), noise_b(9);
    Td3 p(cfg, &init_a), q(cfg, &init_b);
    for (int i = 0; i < 2; ++i) {
        p.update(batch.view(8), &noise_a);
        q.update(batch.view(8), &noise_b);
    }
    p.update(batch.view(5), &noise_a);
    q.update(batch.view(5), &noise_b);
    CHECK(same_state(p, q));

    // after the first calls sized every buffer, no allocation
    {
        std::vector<float> a(8 * 3), q1(8), q2(8), da(8 * 3), dq(8, 1.0f);
        const long before = allocation_count();
        p.update(batch.view(8), &noise_a);
        p.act(batch.x.data(), 8, a.data());
        p.critic().q_values(batch.x.data(), batch.a.data(), 8, q1.data(), q2.data());
        p.critic().action_gradient(1, dq.data(), da.data());
        p.critic().update(batch.x.data(), batch.a.data(), batch.r.data(), batch.x2.data(),
                          batch.done.data(), a.data(), 8);
        CHECK(allocation_count() == before);
        q.update(batch.view(8), &noise_b);
        q.act(batch.x.data(), 8, a.data());
        q.critic().q_values(batch.x.data(), batch.a.data(), 8, q1.data(), q2.data());
        q.critic().action_gradient(1, dq.data(), da.data());
        q.critic().update(batch.x.data(), batch.a.data(), batch.r.data(), batch.x2.data(),
                          batch.done.data(), a.data(), 8);
    }

    // act chunks of max_batch rows: 11 rows = 8 + 3, each row as alone
    std::vector<float> x11(11 * 6), a11(11 * 3), a1(3);
    for (float& v : x11) v = data_rng.uniform(-1, 1);
    p.act(x11.data(), 11, a11.data());
    for (int b = 0; b < 11; ++b) {
        p.act(x11.data() + b * 6, 1, a1.data());
        for (int j = 0; j < 3; ++j) CHECK_NEAR(a11[size_t(b * 3 + j)], a1[size_t(j)], 1e-6);
        for (int j = 0; j < 3; ++j) CHECK(std::fabs(a11[size_t(b * 3 + j)]) <= cfg.action_bound[size_t(j)]);
    }

    // a checkpoint continues bit for bit
    TensorFileWriter w;
    p.save(&w, "ctrl");
    const std::vector<uint8_t> bytes = w.serialize();
    TensorFile f;
    std::string err;
    CHECK(f.parse(bytes.data(), bytes.size(), &err));
    Rng other(123);
    Td3 restored(cfg, &other);
    CHECK(!same_state(restored, p));
    CHECK(restored.load(f, "ctrl", &err));
    CHECK(same_state(restored, p));
    Rng noise_c = noise_a;
    const Td3Stats s1 = p.update(batch.view(8), &noise_a);
    const Td3Stats s2 = restored.update(batch.view(8), &noise_c);
    CHECK(same_state(restored, p));
    CHECK(s1.critic_loss == s2.critic_loss && s1.actor_loss == s2.actor_loss);

    // a checkpoint of another shape is refused with a message, changing nothing
    Td3Config wide = cfg;
    wide.hidden = 20;
    Rng wide_rng(1);
    Td3 other_shape(wide, &wide_rng);
    TensorFileWriter w2;
    other_shape.save(&w2, "ctrl");
    const std::vector<uint8_t> bytes2 = w2.serialize();
    TensorFile f2;
    CHECK(f2.parse(bytes2.data(), bytes2.size(), &err));
    const Td3 before = restored;
    err.clear();
    CHECK(!restored.load(f2, "ctrl", &err));
    CHECK(!err.empty());
    std::printf("mismatched checkpoint: %s\n", err.c_str());
    CHECK(same_state(restored, before));
    // a missing prefix too
    err.clear();
    CHECK(!restored.load(f, "manager", &err) && !err.empty());
    CHECK(same_state(restored, before));
}

// one and two OpenMP threads give the same bits, at a size where the batch runs feature-major
// and the actor's Adam step is split over the threads
void thread_count_case() {
    Td3Config cfg = small_config();
    cfg.input_dim = 12;
    cfg.hidden = 200;
    cfg.max_batch = 64;
    Rng data_rng(4);
    const RandomBatch batch(cfg, &data_rng);
    Rng init_a(8), init_b(8), noise_a(10), noise_b(10);
    Td3 one(cfg, &init_a), two(cfg, &init_b);
    Td3Stats s1, s2;
    for (int i = 0; i < 3; ++i) {
#ifdef _OPENMP
        omp_set_num_threads(1);
#endif
        s1 = one.update(batch.view(i == 2 ? 37 : 64), &noise_a);
#ifdef _OPENMP
        omp_set_num_threads(2);
#endif
        s2 = two.update(batch.view(i == 2 ? 37 : 64), &noise_b);
    }
#ifdef _OPENMP
    omp_set_num_threads(1);
#endif
    CHECK(same_state(one, two));
    CHECK(s1.critic_loss == s2.critic_loss && s1.actor_loss == s2.actor_loss &&
          s1.mean_q1 == s2.mean_q1 && s1.mean_target == s2.mean_target);
}

}  // namespace

int main() {
    // every GEMM kernel family this CPU runs, the one chosen by default last
    const char* default_kernel = gemm_kernel_name();
    for (const char* kernel : {"portable", "avx2", "avx512"}) {
        if (!gemm_kernel_supported(kernel)) continue;
        CHECK(gemm_force_kernel(kernel));
        std::printf("kernel %s\n", kernel);
        tiny_case();
        golden_case();
    }
    CHECK(gemm_force_kernel(default_kernel));
    determinism_and_checkpoints();
    thread_count_case();
    // the opt-in bf16x3 family keeps the same determinism (its products are checked in test_gemm)
    if (gemm_force_kernel("amx_bf16x3")) {
        std::printf("kernel amx_bf16x3: 1 and 2 threads\n");
        thread_count_case();
        CHECK(gemm_force_kernel(default_kernel));
    }
    std::printf("test_rl_td3: ok\n");
    return 0;
}
