// Exact GP: dense Cholesky of K + sn2 I.
#include "gp/exact_gp.h"

#include <cmath>

#include "core/chol.h"

bool ExactGp::fit(const RbfKernel& kern, double log_sn2, const double* X, const double* Y, int n,
                  int out_dim, std::string* error) {
    const int dim = kern.dim;
    kern_ = kern;
    n_ = n;
    out_dim_ = out_dim;
    X_.assign(X, X + size_t(n) * dim);
    // K + sn2 I and its factor
    const double sn2 = std::exp(log_sn2);
    L_.assign(size_t(n) * n, 0.0);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j <= i; ++j)
            L_[i * n + j] = kern.eval(X + i * dim, X + j * dim) + (i == j ? sn2 : 0.0);
    double pivot = 0.0;
    const int failed = chol_factor(L_.data(), n, n, &pivot);
    if (failed >= 0) {
        if (error)
            *error = "exact GP: K + sn2 I is not positive definite (pivot " +
                     std::to_string(failed) + " is " + std::to_string(pivot) + ")";
        return false;
    }
    // alpha = K^-1 Y, column by column, and the log marginal likelihood
    alpha_.assign(size_t(n) * out_dim, 0.0);
    std::vector<double> col(static_cast<size_t>(n));
    const double logdet = chol_logdet(L_.data(), n, n);
    lml_ = 0.0;
    for (int g = 0; g < out_dim; ++g) {
        for (int i = 0; i < n; ++i) col[i] = Y[i * out_dim + g];
        chol_solve(L_.data(), n, n, col.data());
        double fit_term = 0.0;
        for (int i = 0; i < n; ++i) {
            alpha_[i * out_dim + g] = col[i];
            fit_term += Y[i * out_dim + g] * col[i];
        }
        lml_ += -0.5 * fit_term - 0.5 * logdet - 0.5 * n * std::log(2.0 * 3.14159265358979323846);
    }
    return true;
}

void ExactGp::predict(const double* x, double* mean, double* var_latent) const {
    const int dim = kern_.dim;
    std::vector<double> k(static_cast<size_t>(n_));
    for (int i = 0; i < n_; ++i) k[i] = kern_.eval(X_.data() + i * dim, x);
    for (int g = 0; g < out_dim_; ++g) {
        double s = 0.0;
        for (int i = 0; i < n_; ++i) s += k[i] * alpha_[i * out_dim_ + g];
        mean[g] = s;
    }
    tri_solve_l(L_.data(), n_, n_, k.data());
    double vv = 0.0;
    for (int i = 0; i < n_; ++i) vv += k[i] * k[i];
    *var_latent = kern_.eval(x, x) - vv;
}
