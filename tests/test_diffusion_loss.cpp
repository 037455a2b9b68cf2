// NoisePredictionLoss (L_dm): the value against the double reference; every parameter gradient
// (small network) and sampled ones (full size) against central differences of the reference;
// the rng path draws the steps, then the noise, in the documented order; value only without
// gradients; accumulation into existing gradients.
#include <cmath>
#include <vector>

#include "core/rng.h"
#include "diffusion/noise_loss.h"
#include "tests/check.h"
#include "tests/diffusion_reference.h"

namespace {

std::vector<float> random_vector(size_t n, float scale, Rng* rng) {
    std::vector<float> v(n);
    for (float& x : v) x = scale * rng->uniform(-1.0f, 1.0f);
    return v;
}

// net in store (initialised here), B rows; indices as in check_denoiser (all when empty)
void check_loss(const Denoiser& net, ParamStore* store, int B, Rng* rng, double rel,
                std::vector<int> indices = {}) {
    net.init_default(store->values(), rng);
    const int G = net.x_dim(), N = net.config().steps;
    const VpSchedule schedule(N);
    NoisePredictionLoss dm(net, schedule, B);
    const std::vector<float> x0 = random_vector(size_t(B) * G, 1.0f, rng);
    const std::vector<float> cond = random_vector(size_t(B) * net.cond_dim(), 1.5f, rng);
    std::vector<int> steps(static_cast<size_t>(B));
    std::vector<float> eps(size_t(B) * G);
    for (int r = 0; r < B; ++r) steps[size_t(r)] = r % N;
    for (float& v : eps) v = rng->normal();

    // value and gradients against the reference
    store->zero_grad();
    const float loss = dm.loss_with_noise(store->values(), store->grads(), x0.data(), cond.data(),
                                          steps.data(), eps.data(), B);
    std::vector<double> p = to_double(store->values(), size_t(store->size()));
    const std::vector<double> x0d = to_double(x0.data(), x0.size());
    const std::vector<double> cd = to_double(cond.data(), cond.size());
    const std::vector<double> ed = to_double(eps.data(), eps.size());
    auto ref = [&]() { return ref_noise_loss(net, schedule, p, x0d, cd, steps.data(), ed, B); };
    CHECK_NEAR(loss, ref(), 1e-5 * (1 + ref()));
    CHECK(loss > 0.1f);   // an untrained network is far from the noise
    if (indices.empty())
        for (int i = 0; i < net.param_count(); ++i) indices.push_back(net.param_offset() + i);
    int nonzero = 0;
    for (int i : indices) {
        const double fd = central_difference(&p[size_t(i)], 1e-6, ref);
        CHECK_NEAR(store->grads()[i], fd, rel * (1.0 + std::fabs(fd)));
        nonzero += std::fabs(fd) > 1e-4;
    }
    CHECK(nonzero > int(indices.size()) / 2);

    // without gradients: the same value, gradients untouched
    const std::vector<float> saved(store->grads(), store->grads() + store->size());
    const float value_only = dm.loss_with_noise(store->values(), nullptr, x0.data(), cond.data(),
                                                steps.data(), eps.data(), B);
    CHECK(value_only == loss);
    for (int i = 0; i < store->size(); ++i) CHECK(store->grads()[i] == saved[size_t(i)]);

    // the rng path: steps (below(N) per row), then eps (normal, row-major), from the same stream
    Rng a(99), b(99);
    std::vector<int> drawn_steps(static_cast<size_t>(B));
    std::vector<float> drawn_eps(size_t(B) * G);
    for (int& s : drawn_steps) s = int(b.below(uint64_t(N)));
    for (float& v : drawn_eps) v = b.normal();
    ParamStore copy = *store;
    copy.zero_grad();
    store->zero_grad();
    const float l1 = dm.loss_and_backward(store->values(), store->grads(), x0.data(), cond.data(), B, &a);
    const float l2 = dm.loss_with_noise(copy.values(), copy.grads(), x0.data(), cond.data(),
                                        drawn_steps.data(), drawn_eps.data(), B);
    CHECK(l1 == l2 && a.next_u64() == b.next_u64());
    for (int i = 0; i < store->size(); ++i) CHECK(store->grads()[i] == copy.grads()[i]);

    // gradients accumulate: a second call adds the same again
    dm.loss_with_noise(copy.values(), copy.grads(), x0.data(), cond.data(), drawn_steps.data(),
                       drawn_eps.data(), B);
    for (int i = 0; i < store->size(); ++i) {
        const double twice = 2.0 * store->grads()[i];
        CHECK_NEAR(copy.grads()[i], twice, 1e-6 * (1.0 + std::fabs(twice)));
    }
}

}  // namespace

int main() {
    Rng rng(17);
    {
        ParamStore store;
        Denoiser net(DenoiserConfig{3, 5, 10, 8, 6}, &store);
        check_loss(net, &store, 12, &rng, 1e-6);
    }
    {
        ParamStore store;
        Denoiser net(DenoiserConfig{2, 32, 256, 16, 5}, &store);
        std::vector<int> indices;
        for (int k = 0; k < 150; ++k) indices.push_back(int(rng.below(uint64_t(store.size()))));
        // the time MLP's range is small: sample it on its own too
        const Mlp& t = net.time_mlp();
        for (int k = 0; k < 30; ++k) indices.push_back(t.param_offset() + int(rng.below(uint64_t(t.param_count()))));
        check_loss(net, &store, 10, &rng, 1e-6, indices);
    }
    return 0;
}
