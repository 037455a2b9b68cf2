#include "nn/params.h"

#include <cmath>
#include <cstring>

int ParamStore::reserve(int count) {
    const int offset = size();
    values_.resize(values_.size() + size_t(count), 0.0f);
    grads_.resize(grads_.size() + size_t(count), 0.0f);
    return offset;
}

void ParamStore::zero_grad() {
    if (!grads_.empty()) std::memset(grads_.data(), 0, grads_.size() * sizeof(float));
}

bool copy_values(const ParamStore& source, ParamStore* target) {
    if (source.size() != target->size()) return false;
    if (source.size() > 0)
        std::memcpy(target->values(), source.values(), size_t(source.size()) * sizeof(float));
    return true;
}

bool polyak_update(const ParamStore& source, float tau, ParamStore* target) {
    if (source.size() != target->size()) return false;
    const float keep = 1.0f - tau;
    const float* s = source.values();
    float* t = target->values();
    const int n = source.size();
    for (int i = 0; i < n; ++i) t[i] = keep * t[i] + tau * s[i];
    return true;
}

double grad_norm(const ParamStore& store) {
    const float* g = store.grads();
    const int n = store.size();
    double sum = 0.0;
    for (int i = 0; i < n; ++i) sum += double(g[i]) * double(g[i]);
    return std::sqrt(sum);
}

double grad_distance(const ParamStore& store, const float* reference) {
    const float* g = store.grads();
    const int n = store.size();
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
        const double d = double(g[i]) - double(reference[i]);
        sum += d * d;
    }
    return std::sqrt(sum);
}

double clip_grad_norm(ParamStore* store, float max_norm) {
    const double norm = grad_norm(*store);
    const double factor = double(max_norm) / (norm + 1e-6);
    if (factor < 1.0) {
        const float f = float(factor);
        float* g = store->grads();
        const int n = store->size();
        for (int i = 0; i < n; ++i) g[i] *= f;
    }
    return norm;
}
