// DdpmSampler: the reverse chain against the double reference; the rng path draws x_N, then the
// z of each step, in the documented layout; acting and differentiable modes give the same bits;
// the gradient through the whole sampled chain (all N denoiser calls, the clamps, the posterior
// mean), with the noises fixed, against central differences of the double reference, w.r.t.
// every parameter of a small network and sampled ones of the full-size network. Cases: an
// untrained network (the first steps' x0 mostly clip), a schedule altered so the final clamp
// clips too, and a network scaled so every x0 clips (then the gradient is exactly zero).
#include <cmath>
#include <vector>

#include "core/rng.h"
#include "diffusion/ddpm_sampler.h"
#include "tests/check.h"
#include "tests/diffusion_reference.h"

namespace {

std::vector<float> random_vector(size_t n, float scale, Rng* rng) {
    std::vector<float> v(n);
    for (float& x : v) x = scale * rng->uniform(-1.0f, 1.0f);
    return v;
}

struct ChainCase {
    int B = 3;
    double rel = 0;              // tolerance of a gradient entry, relative to 1 + |fd|
    std::vector<int> indices;    // store entries checked by finite differences; all when empty
};

// runs net (its store already initialised) through the chain of schedule and checks forward
// and backward against the reference; returns what the reference's clamps did
RefChainStats check_chain(const Denoiser& net, const VpSchedule& schedule, ParamStore* store,
                          ChainCase cc, Rng* rng) {
    const int B = cc.B, G = net.x_dim();
    const std::vector<float> cond = random_vector(size_t(B) * net.cond_dim(), 1.5f, rng);
    const std::vector<float> w = random_vector(size_t(B) * G, 1.0f, rng);   // d loss / d sample
    DdpmSampler chain(net, schedule, B + 2, SamplerMode::differentiable);
    std::vector<double> p = to_double(store->values(), size_t(store->size()));
    const std::vector<double> cd = to_double(cond.data(), cond.size());
    const std::vector<double> wd = to_double(w.data(), w.size());

    // noises that put no clamp input within reach of a finite-difference step of its kink
    std::vector<float> noise(size_t(chain.noise_size(B)));
    std::vector<double> nd, ref;
    RefChainStats stats;
    for (int attempt = 0; attempt == 0 || stats.margin <= 1e-3; ++attempt) {
        CHECK(attempt < 10);
        for (float& v : noise) v = rng->normal();
        nd = to_double(noise.data(), noise.size());
        stats = RefChainStats();
        ref = ref_chain(net, schedule, p, cd, nd, B, &stats);
    }

    // forward against the reference, inside [-1, 1]
    std::vector<float> x(size_t(B) * G);
    chain.sample_with_noise(store->values(), cond.data(), B, noise.data(), x.data());
    for (size_t k = 0; k < ref.size(); ++k) {
        CHECK_NEAR(x[k], ref[k], 2e-5);
        CHECK(x[k] >= -1.0f && x[k] <= 1.0f);
    }

    // backward into zeroed gradients against central differences of the reference
    store->zero_grad();
    chain.backward(store->values(), store->grads(), w.data());
    auto loss = [&]() { return weighted_sum(ref_chain(net, schedule, p, cd, nd, B, nullptr), wd); };
    std::vector<int> indices = cc.indices;
    if (indices.empty())
        for (int i = 0; i < net.param_count(); ++i) indices.push_back(net.param_offset() + i);
    for (int i : indices) {
        const double fd = central_difference(&p[size_t(i)], 1e-6, loss);
        CHECK_NEAR(store->grads()[i], fd, cc.rel * (1.0 + std::fabs(fd)));
    }

    // a second backward of the same sample adds the same gradients again
    const std::vector<float> once(store->grads(), store->grads() + store->size());
    chain.backward(store->values(), store->grads(), w.data());
    for (int i = 0; i < store->size(); ++i) {
        const double twice = 2.0 * once[size_t(i)];
        CHECK_NEAR(store->grads()[i], twice, 1e-6 * (1.0 + std::fabs(twice)));
    }
    // the caller inspects the gradients of one backward
    for (int i = 0; i < store->size(); ++i) store->grads()[i] = once[size_t(i)];
    return stats;
}

// the number of gradient entries that are not zero
int nonzero_grads(const ParamStore& store) {
    int n = 0;
    for (int i = 0; i < store.size(); ++i) n += store.grads()[i] != 0.0f;
    return n;
}

}  // namespace

int main() {
    Rng rng(23);
    const VpSchedule schedule(5);
    DenoiserConfig small{2, 3, 16, 8, 5};

    // sampling paths: the rng's draws in the documented layout, both modes, same bits
    {
        ParamStore store;
        Denoiser net(small, &store);
        net.init_default(store.values(), &rng);
        const int B = 4, G = 2;
        const std::vector<float> cond = random_vector(size_t(B) * 3, 1.0f, &rng);
        DdpmSampler acting(net, schedule, B, SamplerMode::acting);
        DdpmSampler recorded(net, schedule, 8, SamplerMode::differentiable);
        CHECK(acting.noise_size(B) == 5 * B * G);
        Rng a(4), b(4);
        std::vector<float> x1(size_t(B) * G), x2(size_t(B) * G), x3(size_t(B) * G);
        acting.sample(store.values(), cond.data(), B, &a, x1.data());
        std::vector<float> noise(size_t(acting.noise_size(B)));
        for (float& v : noise) v = b.normal();
        CHECK(a.next_u64() == b.next_u64());
        recorded.sample_with_noise(store.values(), cond.data(), B, noise.data(), x2.data());
        acting.sample_with_noise(store.values(), cond.data(), B, noise.data(), x3.data());
        for (size_t k = 0; k < x1.size(); ++k) CHECK(x1[k] == x2[k] && x1[k] == x3[k]);
        // another x_N gives another sample
        std::vector<float> shifted = noise;
        for (int k = 0; k < B * G; ++k) shifted[size_t(k)] += 0.3f;
        acting.sample_with_noise(store.values(), cond.data(), B, shifted.data(), x3.data());
        bool differs = false;
        for (size_t k = 0; k < x1.size(); ++k) differs |= x3[k] != x1[k];
        CHECK(differs);
        // a batch of 1 is a row of a batch: row 2 alone, with its noises
        std::vector<float> row_noise(size_t(5) * G);
        for (int blk = 0; blk < 5; ++blk)
            for (int j = 0; j < G; ++j)
                row_noise[size_t(blk * G + j)] = noise[size_t((blk * B + 2) * G + j)];
        float one[2];
        acting.sample_with_noise(store.values(), cond.data() + 2 * 3, 1, row_noise.data(), one);
        CHECK_NEAR(one[0], x1[4], 1e-6);
        CHECK_NEAR(one[1], x1[5], 1e-6);
    }

    // an untrained small network, every parameter
    {
        ParamStore store;
        Denoiser net(small, &store);
        net.init_default(store.values(), &rng);
        ChainCase cc;
        cc.B = 3;
        cc.rel = 1e-6;
        const RefChainStats st = check_chain(net, schedule, &store, cc, &rng);
        CHECK(st.x0_clipped > 0 && st.x0_clipped < st.x0_total);   // both kinds of entries
        CHECK(nonzero_grads(store) > store.size() / 2);
    }

    // the final clamp clipping too: c1 of the last step made 2.5
    {
        ParamStore store;
        Denoiser net(small, &store);
        net.init_default(store.values(), &rng);
        VpSchedule altered = schedule;
        altered.posterior_c1[0] = 2.5f;
        ChainCase cc;
        cc.B = 6;
        cc.rel = 1e-6;
        const RefChainStats st = check_chain(net, altered, &store, cc, &rng);
        CHECK(st.final_clipped > 0 && st.final_clipped < st.final_total);
        CHECK(st.x0_clipped > 0 && st.x0_clipped < st.x0_total);
    }

    // every x0 clipped (the trunk's output layer scaled up): no gradient reaches the parameters
    {
        ParamStore store;
        Denoiser net(small, &store);
        net.init_default(store.values(), &rng);
        const MlpLayer& out = net.trunk().layer(net.trunk().layer_count() - 1);
        for (int k = 0; k < out.out * out.in; ++k) store.values()[out.weight + k] *= 1e4f;
        ChainCase cc;
        cc.B = 3;
        cc.rel = 1e-9;
        const RefChainStats st = check_chain(net, schedule, &store, cc, &rng);
        CHECK(st.x0_clipped == st.x0_total);
        CHECK(nonzero_grads(store) == 0);
    }

    // the full-size denoiser, sampled entries of every layer
    {
        ParamStore store;
        Denoiser net(DenoiserConfig{2, 32, 256, 16, 5}, &store);
        net.init_default(store.values(), &rng);
        ChainCase cc;
        cc.B = 4;
        cc.rel = 2e-6;
        for (const Mlp* m : {&net.time_mlp(), &net.trunk()})
            for (int l = 0; l < m->layer_count(); ++l) {
                const MlpLayer& L = m->layer(l);
                for (int k = 0; k < 8; ++k) cc.indices.push_back(L.weight + int(rng.below(uint64_t(L.in * L.out))));
                for (int k = 0; k < 3; ++k) cc.indices.push_back(L.bias + int(rng.below(uint64_t(L.out))));
            }
        const RefChainStats st = check_chain(net, schedule, &store, cc, &rng);
        CHECK(st.x0_clipped < st.x0_total);
        CHECK(nonzero_grads(store) > store.size() / 2);
    }
    return 0;
}
