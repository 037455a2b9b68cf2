#include "nn/adam.h"

#include <cassert>
#include <cmath>

#include "core/vector_clones.h"

namespace {

struct AdamFactors {
    float beta1, one_minus_beta1, beta2, one_minus_beta2, eps, weight_decay;
    float step_size;   // lr / (1 - beta1^t)
    float bias2_sqrt;  // sqrt(1 - beta2^t)
};

// the update of p (n) from g (n) and the moments m, v (n), in torch's operand order
// (add with alpha, addcmul, addcdiv)
VECTOR_CLONES void adam_update(const AdamFactors& f, const float* g, float* p, float* m,
                                  float* v, int n) {
    for (int i = 0; i < n; ++i) {
        const float grad = g[i] + f.weight_decay * p[i];
        m[i] = m[i] * f.beta1 + f.one_minus_beta1 * grad;
        v[i] = v[i] * f.beta2 + f.one_minus_beta2 * grad * grad;
        const float denom = std::sqrt(v[i]) / f.bias2_sqrt + f.eps;
        p[i] = p[i] + (-f.step_size) * m[i] / denom;
    }
}

}  // namespace

Adam::Adam(int param_count, const AdamConfig& cfg)
    : config(cfg), m(size_t(param_count), 0.0f), v(size_t(param_count), 0.0f) {}

void Adam::step(ParamStore* store) {
    assert(size_t(store->size()) == m.size());
    step_count += 1;
    const double bias1 = 1.0 - std::pow(config.beta1, double(step_count));
    const double bias2 = 1.0 - std::pow(config.beta2, double(step_count));
    AdamFactors f;
    f.beta1 = float(config.beta1);
    f.one_minus_beta1 = float(1.0 - config.beta1);
    f.beta2 = float(config.beta2);
    f.one_minus_beta2 = float(1.0 - config.beta2);
    f.eps = float(config.eps);
    f.weight_decay = float(config.weight_decay);
    f.step_size = float(config.lr / bias1);
    f.bias2_sqrt = float(std::sqrt(bias2));
    adam_update(f, store->grads(), store->values(), m.data(), v.data(), store->size());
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
