// Denoiser: forward against the independent double reference (sinusoid, time MLP, trunk input
// order [x, t_emb, cond]); every parameter gradient (trunk and, through t_emb, the time MLP) and
// the x gradient against central differences of the double reference, for a small network
// placed after another one in its store and for the full-size one on sampled entries; backward
// without parameter gradients; accumulation; config validation; determinism.
#include <cmath>
#include <string>
#include <vector>

#include "core/rng.h"
#include "diffusion/denoiser.h"
#include "tests/check.h"
#include "tests/diffusion_reference.h"

namespace {

std::vector<float> random_vector(size_t n, float scale, Rng* rng) {
    std::vector<float> v(n);
    for (float& x : v) x = scale * rng->uniform(-1.0f, 1.0f);
    return v;
}

// the float backward against central differences (step 1e-6, error ~1e-9) of the double
// reference; the analytic gradients carry the float rounding of sums over the batch and over
// up to 256 products of O(1) terms
void check_close(double got, double want, double rel) {
    CHECK_NEAR(got, want, rel * (1.0 + std::fabs(want)));
}

// checks net (already in store) on B rows; indices: the store entries to check by finite
// differences (all of the network's when empty)
void check_denoiser(const Denoiser& net, ParamStore* store, int B, Rng* rng, double rel,
                    std::vector<int> indices = {}) {
    net.init_default(store->values(), rng);
    const int G = net.x_dim(), C = net.cond_dim();
    const std::vector<float> x = random_vector(size_t(B) * G, 2.0f, rng);
    const std::vector<float> cond = random_vector(size_t(B) * C, 1.5f, rng);
    const std::vector<float> w = random_vector(size_t(B) * G, 1.0f, rng);   // d loss / d eps
    std::vector<int> steps(static_cast<size_t>(B));
    for (int r = 0; r < B; ++r) steps[size_t(r)] = r % net.config().steps;   // 0, 1, ... all
    DenoiserTape tape(net, B + 3);

    // forward against the reference; the tape keeps the output
    const float* eps = net.forward(store->values(), x.data(), steps.data(), cond.data(), B, &tape);
    CHECK(eps == tape.output() && tape.batch() == B);
    std::vector<double> p = to_double(store->values(), size_t(store->size()));
    std::vector<double> xd = to_double(x.data(), x.size());
    const std::vector<double> cd = to_double(cond.data(), cond.size());
    const std::vector<double> wd = to_double(w.data(), w.size());
    const std::vector<double> ref = ref_denoiser(net, p, xd, steps.data(), cd, B);
    for (size_t k = 0; k < ref.size(); ++k) CHECK_NEAR(eps[k], ref[k], 1e-5 * (1 + std::fabs(ref[k])));

    // backward into zeroed gradients against central differences
    store->zero_grad();
    std::vector<float> dx(x.size());
    net.backward(store->values(), store->grads(), &tape, w.data(), dx.data());
    auto loss = [&]() { return weighted_sum(ref_denoiser(net, p, xd, steps.data(), cd, B), wd); };
    if (indices.empty())
        for (int i = 0; i < net.param_count(); ++i) indices.push_back(net.param_offset() + i);
    int nonzero = 0;
    for (int i : indices) {
        const double fd = central_difference(&p[size_t(i)], 1e-6, loss);
        check_close(store->grads()[i], fd, rel);
        nonzero += std::fabs(fd) > 1e-4;
    }
    CHECK(nonzero > int(indices.size()) / 2);   // the check compared real gradients
    for (int i = 0; i < net.param_offset(); ++i) CHECK(store->grads()[i] == 0.0f);
    for (size_t k = 0; k < xd.size(); ++k) check_close(dx[k], central_difference(&xd[k], 1e-6, loss), rel);

    // without parameter gradients: the same dx bits, gradients untouched
    const std::vector<float> saved(store->grads(), store->grads() + store->size());
    std::vector<float> dx2(x.size());
    net.backward(store->values(), nullptr, &tape, w.data(), dx2.data());
    for (size_t k = 0; k < dx.size(); ++k) CHECK(dx2[k] == dx[k]);
    for (int i = 0; i < store->size(); ++i) CHECK(store->grads()[i] == saved[size_t(i)]);

    // a second backward adds the same gradients again, here without dx
    net.backward(store->values(), store->grads(), &tape, w.data(), nullptr);
    for (int i = 0; i < store->size(); ++i) {
        const double twice = 2.0 * saved[size_t(i)];
        CHECK_NEAR(store->grads()[i], twice, 1e-6 * (1.0 + std::fabs(twice)));
    }

    // the same forward again gives the same bits
    std::vector<float> first(eps, eps + x.size());
    DenoiserTape other(net, B);
    const float* again = net.forward(store->values(), x.data(), steps.data(), cond.data(), B, &other);
    for (size_t k = 0; k < first.size(); ++k) CHECK(again[k] == first[k]);
}

}  // namespace

int main() {
    Rng rng(5);

    // config validation
    std::string error;
    CHECK(denoiser_config_valid(DenoiserConfig(), &error));
    DenoiserConfig bad;
    bad.t_dim = 7;
    CHECK(!denoiser_config_valid(bad, &error) && error.find("t_dim") != std::string::npos);
    bad = DenoiserConfig();
    bad.steps = 0;
    CHECK(!denoiser_config_valid(bad, &error) && error.find("steps") != std::string::npos);

    // a small network behind another range of the store: every entry
    {
        ParamStore store;
        store.reserve(37);
        DenoiserConfig c;
        c.x_dim = 3;
        c.cond_dim = 4;
        c.hidden = 12;
        c.t_dim = 8;
        c.steps = 7;
        Denoiser net(c, &store);
        CHECK(net.param_offset() == 37 && net.param_offset() + net.param_count() == store.size());
        CHECK(net.time_mlp().sizes() == std::vector<int>({8, 16, 8}));
        CHECK(net.trunk().sizes() == std::vector<int>({3 + 8 + 4, 12, 12, 12, 3}));
        CHECK(net.trunk().param_offset() == net.time_mlp().param_offset() + net.time_mlp().param_count());
        check_denoiser(net, &store, 9, &rng, 1e-6);
    }

    // the full-size HIDI denoiser (subgoal 2, state 30 + goal 2): sampled entries of both MLPs
    {
        ParamStore store;
        Denoiser net(DenoiserConfig{2, 32, 256, 16, 5}, &store);
        CHECK(net.param_count() == (16 * 32 + 32) + (32 * 16 + 16) + (50 * 256 + 256) +
                                       2 * (256 * 256 + 256) + (256 * 2 + 2));
        std::vector<int> indices;
        const Mlp& t = net.time_mlp();
        for (int k = 0; k < 40; ++k) indices.push_back(t.param_offset() + int(rng.below(uint64_t(t.param_count()))));
        const Mlp& tr = net.trunk();
        for (int l = 0; l < tr.layer_count(); ++l) {
            const MlpLayer& L = tr.layer(l);
            for (int k = 0; k < 20; ++k) indices.push_back(L.weight + int(rng.below(uint64_t(L.in * L.out))));
            for (int k = 0; k < 5; ++k) indices.push_back(L.bias + int(rng.below(uint64_t(L.out))));
        }
        check_denoiser(net, &store, 6, &rng, 2e-6, indices);
    }
    return 0;
}
