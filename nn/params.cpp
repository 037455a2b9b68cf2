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

namespace {

// sum over i < n of (a[i] - b[i])^2 (b null: of a[i]^2) in double, element i into partial sum
// i % 8 in increasing i, the eight added in a fixed tree at the end: eight independent chains
// instead of one long one, the same bits on every machine
template <bool kDifference>
double sum_squares(const float* a, const float* b, int n) {
    const auto term = [&](int i) {
        const double d = kDifference ? double(a[i]) - double(b[i]) : double(a[i]);
        return d * d;
    };
    double s[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    int i = 0;
    for (; i + 8 <= n; i += 8)
        for (int j = 0; j < 8; ++j) s[j] += term(i + j);
    for (int j = 0; i < n; ++i, ++j) s[j] += term(i);
    return ((s[0] + s[1]) + (s[2] + s[3])) + ((s[4] + s[5]) + (s[6] + s[7]));
}

}  // namespace

double grad_norm(const ParamStore& store) {
    return std::sqrt(sum_squares<false>(store.grads(), nullptr, store.size()));
}

double grad_distance(const ParamStore& store, const float* reference) {
    return std::sqrt(sum_squares<true>(store.grads(), reference, store.size()));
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
