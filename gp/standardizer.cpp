// Standardizer: two-pass mean and standard deviation per column.
#include "gp/standardizer.h"

#include <cmath>

void Standardizer::set_identity(int dim) {
    mean.assign(size_t(dim), 0.0);
    std.assign(size_t(dim), 1.0);
}

void Standardizer::fit(const double* X, int n, int dim, double min_std) {
    mean.resize(size_t(dim));
    std.resize(size_t(dim));
    for (int d = 0; d < dim; ++d) {
        double s = 0.0;
        for (int i = 0; i < n; ++i) s += X[i * dim + d];
        const double mu = s / n;
        double v = 0.0;
        for (int i = 0; i < n; ++i) {
            const double u = X[i * dim + d] - mu;
            v += u * u;
        }
        const double sd = std::sqrt(v / n);
        mean[d] = mu;
        std[d] = sd >= min_std ? sd : 1.0;
    }
}

void Standardizer::apply(const double* X, int n, double* Z) const {
    const int dim = this->dim();
    for (int i = 0; i < n; ++i)
        for (int d = 0; d < dim; ++d) Z[i * dim + d] = (X[i * dim + d] - mean[d]) / std[d];
}
