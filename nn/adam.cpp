#include "nn/adam.h"

#include <cassert>
#include <cmath>

#include "core/vector_clones.h"
#include "nn/two_tasks.h"

namespace {

struct AdamFactors {
    float beta1, one_minus_beta1, beta2, one_minus_beta2, eps, weight_decay;
    float step_size;   // lr / (1 - beta1^t)
    float bias2_sqrt;  // sqrt(1 - beta2^t)
};

// the update of parameter p from its gradient g and moments m, v, in torch's operand order
// (add with alpha, addcmul, addcdiv); returns the new p
INLINE_KERNEL float adam_element(const AdamFactors& f, float g, float p, float* m, float* v) {
    const float grad = g + f.weight_decay * p;
    *m = *m * f.beta1 + f.one_minus_beta1 * grad;
    *v = *v * f.beta2 + f.one_minus_beta2 * grad * grad;
    const float denom = std::sqrt(*v) / f.bias2_sqrt + f.eps;
    return p + (-f.step_size) * *m / denom;
}

// p (n), m, v (n) updated from g (n); the arrays do not overlap (restrict: the loop vectorises
// without run-time overlap checks)
VECTOR_CLONES void adam_update(const AdamFactors& f, const float* __restrict__ g,
                               float* __restrict__ p, float* __restrict__ m, float* __restrict__ v,
                               int n) {
    for (int i = 0; i < n; ++i) p[i] = adam_element(f, g[i], p[i], m + i, v + i);
}

// the same, then t (n) = keep t + tau p with the new p (polyak_update's arithmetic)
VECTOR_CLONES void adam_update_polyak(const AdamFactors& f, const float* __restrict__ g,
                                      float* __restrict__ p, float* __restrict__ m,
                                      float* __restrict__ v, float keep, float tau,
                                      float* __restrict__ t, int n) {
    for (int i = 0; i < n; ++i) {
        const float updated = adam_element(f, g[i], p[i], m + i, v + i);
        p[i] = updated;
        t[i] = keep * t[i] + tau * updated;
    }
}

// the factors of adam's step step_count
AdamFactors step_factors(const Adam& adam) {
    const AdamConfig& config = adam.config;
    const double bias1 = 1.0 - std::pow(config.beta1, double(adam.step_count));
    const double bias2 = 1.0 - std::pow(config.beta2, double(adam.step_count));
    AdamFactors f;
    f.beta1 = float(config.beta1);
    f.one_minus_beta1 = float(1.0 - config.beta1);
    f.beta2 = float(config.beta2);
    f.one_minus_beta2 = float(1.0 - config.beta2);
    f.eps = float(config.eps);
    f.weight_decay = float(config.weight_decay);
    f.step_size = float(config.lr / bias1);
    f.bias2_sqrt = float(std::sqrt(bias2));
    return f;
}

// below this many parameters a step is not worth a second thread
constexpr int kTwoThreadsFrom = 1 << 15;

}  // namespace

Adam::Adam(int param_count, const AdamConfig& cfg)
    : config(cfg), m(size_t(param_count), 0.0f), v(size_t(param_count), 0.0f) {}

void Adam::step(ParamStore* store) {
    assert(size_t(store->size()) == m.size());
    begin_step();
    update_range(store, 0, store->size(), 0.0f, nullptr);
}

void Adam::step(ParamStore* store, float tau, ParamStore* target) {
    assert(size_t(store->size()) == m.size() && target->size() == store->size());
    begin_step();
    update_range(store, 0, store->size(), tau, target);
}

void Adam::begin_step() { step_count += 1; }

void Adam::update_range(ParamStore* store, int offset, int count, float tau, ParamStore* target) {
    assert(offset >= 0 && count >= 0 && size_t(offset) + size_t(count) <= m.size());
    assert(!target || target->size() == store->size());
    const AdamFactors f = step_factors(*this);
    const float* g = store->grads() + offset;
    float* p = store->values() + offset;
    float* mo = m.data() + offset;
    float* vo = v.data() + offset;
    if (!target) {
        run_in_two_parts(count, 16, count >= kTwoThreadsFrom, [&](int i, int n) {
            adam_update(f, g + i, p + i, mo + i, vo + i, n);
        });
        return;
    }
    float* t = target->values() + offset;
    run_in_two_parts(count, 16, count >= kTwoThreadsFrom, [&](int i, int n) {
        adam_update_polyak(f, g + i, p + i, mo + i, vo + i, 1.0f - tau, tau, t + i, n);
    });
}

void adam_save(const Adam& adam, const std::string& prefix, TensorFileWriter* writer) {
    writer->add_f32(prefix + "/m", adam.m.data(), {uint64_t(adam.m.size())});
    writer->add_f32(prefix + "/v", adam.v.data(), {uint64_t(adam.v.size())});
    const int64_t step = adam.step_count;
    writer->add_i64(prefix + "/step", &step, {1});
}

bool adam_load(const TensorFile& file, const std::string& prefix, Adam* adam, std::string* error) {
    const uint64_t n = adam->m.size();
    int64_t step = 0;
    if (!file.read_f32(prefix + "/m", adam->m.data(), {n}, error) ||
        !file.read_f32(prefix + "/v", adam->v.data(), {n}, error) ||
        !file.read_i64(prefix + "/step", &step, {1}, error))
        return false;
    if (step < 0) {
        if (error) *error = prefix + "/step: negative step count";
        return false;
    }
    adam->step_count = step;
    return true;
}
