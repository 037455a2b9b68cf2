// Adam: a two-step example computed by hand (every moment and parameter), without and with
// weight decay, against torch.optim.Adam's formulas; and the state after the steps. The fused
// polyak form, a step taken range by range, and one and two threads against step + polyak_update,
// bit for bit.
#include <cmath>
#include <cstring>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "core/rng.h"
#include "nn/adam.h"
#include "tests/check.h"

namespace {

// p = {0.5, -1, 2}; gradients {0.1, -0.2, 0} then {-0.3, 0.4, 0.001}; lr 0.01, betas
// (0.9, 0.999), eps 1e-8. Bias corrections: step 1: 1 - 0.9 = 0.1, 1 - 0.999 = 0.001;
// step 2: 1 - 0.81 = 0.19, 1 - 0.998001 = 0.001999.
struct Expected {
    double m[3], v[3], p[3];
};

void run(double weight_decay, const Expected& step1, const Expected& step2) {
    ParamStore store;
    store.reserve(3);
    const float p0[3] = {0.5f, -1.0f, 2.0f};
    const float g1[3] = {0.1f, -0.2f, 0.0f};
    const float g2[3] = {-0.3f, 0.4f, 0.001f};
    for (int i = 0; i < 3; ++i) store.values()[i] = p0[i];
    AdamConfig cfg;
    cfg.lr = 0.01;
    cfg.weight_decay = weight_decay;
    Adam opt(store.size(), cfg);
    CHECK(opt.step_count == 0);

    const float* grads[2] = {g1, g2};
    const Expected* want[2] = {&step1, &step2};
    for (int s = 0; s < 2; ++s) {
        for (int i = 0; i < 3; ++i) store.grads()[i] = grads[s][i];
        opt.step(&store);
        CHECK(opt.step_count == s + 1);
        for (int i = 0; i < 3; ++i) {
            // the hand numbers are for exact decimals, the inputs are their float roundings:
            // m within a few float ulps of its terms (<= 0.04, ulp 3.7e-9), v (a sum of two
            // positive terms) to 1e-6 relative, parameters within a few ulps of values <= 2
            CHECK_NEAR(opt.m[size_t(i)], want[s]->m[i], 1e-8);
            CHECK_NEAR(opt.v[size_t(i)], want[s]->v[i], 1e-6 * want[s]->v[i] + 1e-15);
            CHECK_NEAR(store.values()[i], want[s]->p[i], 5e-7);
        }
        // the gradients are read, not changed
        for (int i = 0; i < 3; ++i) CHECK(store.grads()[i] == grads[s][i]);
    }
}

bool same_bits(const std::vector<float>& a, const float* b) {
    return std::memcmp(a.data(), b, a.size() * sizeof(float)) == 0;
}

// the fused and split forms give step's bits: step with a target equals step then
// polyak_update; a step taken range by range (in reverse order) equals one step; and a store
// large enough to be split over two threads gives the same bits on one and on two
void check_fused_forms() {
    const int n = 40000;   // above the size Adam splits over two threads
    Rng rng(3);
    ParamStore base, target_base;
    base.reserve(n);
    target_base.reserve(n);
    for (int i = 0; i < n; ++i) {
        base.values()[i] = rng.uniform(-1.0f, 1.0f);
        base.grads()[i] = rng.uniform(-0.1f, 0.1f);
        target_base.values()[i] = rng.uniform(-1.0f, 1.0f);
    }
    const AdamConfig cfg{1e-3, 0.9, 0.999, 1e-8, 1e-4};
    const float tau = 0.005f;
    // reference on one thread: step, then polyak_update, twice
#ifdef _OPENMP
    omp_set_num_threads(1);
#endif
    ParamStore ref = base, ref_target = target_base;
    Adam ref_opt(n, cfg);
    for (int s = 0; s < 2; ++s) {
        ref_opt.step(&ref);
        CHECK(polyak_update(ref, tau, &ref_target));
    }
    const std::vector<float> want(ref.values(), ref.values() + n);
    const std::vector<float> want_target(ref_target.values(), ref_target.values() + n);
    for (const int threads : {1, 2}) {
#ifdef _OPENMP
        omp_set_num_threads(threads);
#else
        (void)threads;
#endif
        // fused
        ParamStore p = base, t = target_base;
        Adam opt(n, cfg);
        for (int s = 0; s < 2; ++s) opt.step(&p, tau, &t);
        CHECK(same_bits(want, p.values()) && same_bits(want_target, t.values()));
        CHECK(same_bits(ref_opt.m, opt.m.data()) && same_bits(ref_opt.v, opt.v.data()));
        // by ranges, the second range first
        ParamStore q = base, u = target_base;
        Adam ranged(n, cfg);
        const int cut = 12345;
        for (int s = 0; s < 2; ++s) {
            ranged.begin_step();
            ranged.update_range(&q, cut, n - cut, tau, &u);
            ranged.update_range(&q, 0, cut, tau, &u);
        }
        CHECK(ranged.step_count == 2);
        CHECK(same_bits(want, q.values()) && same_bits(want_target, u.values()));
    }
#ifdef _OPENMP
    omp_set_num_threads(1);
#endif
}

}  // namespace

int main() {
    // no weight decay.
    // step 1: m = 0.1 g, v = 0.001 g^2; the update is lr m/0.1 / (sqrt(v/0.001) + eps)
    //   = lr g / (|g| + 1e-8): p = 0.5 - 0.01 * 0.1/(0.1 + 1e-8) = 0.490000001,
    //   -1 + 0.01 * 0.2/(0.2 + 1e-8) = -0.9900000005; a zero gradient leaves 2 unchanged.
    // step 2: m = 0.9 m + 0.1 g = {-0.021, 0.022, 0.0001};
    //   v = 0.999 v + 0.001 g^2 = {9.999e-5, 1.9996e-4, 1e-9};
    //   p -= 0.01 (m/0.19) / (sqrt(v/0.001999) + 1e-8):
    //   0.490000001 + 0.01 * 0.1105263 / 0.2236524 = 0.4949418991,
    //   -0.9900000005 - 0.01 * 0.1157895 / 0.3162805 = -0.9936610357,
    //   2 - 0.01 * 0.000526316 / 0.000707284 = 1.992558737
    run(0.0, Expected{{0.01, -0.02, 0.0}, {1e-5, 4e-5, 0.0}, {0.490000001, -0.9900000005, 2.0}},
        Expected{{-0.021, 0.022, 0.0001},
                 {9.999e-5, 1.9996e-4, 1e-9},
                 {0.4949418991, -0.9936610357, 1.992558737}});
    // weight decay 0.1: the gradient gains 0.1 p before the moments.
    // step 1: g = {0.1 + 0.05, -0.2 - 0.1, 0 + 0.2} = {0.15, -0.3, 0.2}; m = 0.1 g,
    //   v = 0.001 g^2; p moves by lr g/(|g| + 1e-8): {0.4900000007, -0.9900000003, 1.990000001}
    // step 2: g = g2 + 0.1 p1 = {-0.2509999999, 0.301, 0.2000000001};
    //   m = {-0.0116, 0.0031, 0.038}; v = {8.547849997e-5, 1.80511e-4, 7.996000002e-5};
    //   p = {0.4929524491, -0.9905429538, 1.980000001}
    run(0.1,
        Expected{{0.015, -0.03, 0.02},
                 {2.25e-5, 9e-5, 4e-5},
                 {0.4900000007, -0.9900000003, 1.990000001}},
        Expected{{-0.01159999999, 0.003099999997, 0.038},
                 {8.547849997e-5, 1.80511e-4, 7.996000002e-5},
                 {0.4929524491, -0.9905429538, 1.980000001}});
    check_fused_forms();
    std::printf("nn adam ok\n");
    return 0;
}
