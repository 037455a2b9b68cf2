// Exact GP regression, the reference the sparse GP is checked against: zero mean, RBF kernel,
// Gaussian noise sn2 = exp(log_sn2), one output per column of Y sharing the kernel.
//
//   K = k(X, X) + sn2 I = L L^T,  alpha = K^-1 Y
//   mean(x*) = k(X, x*)^T alpha,  latent variance k** - v^T v with v = L^-1 k(X, x*)
//   log marginal likelihood = sum over columns y of
//                             -y^T K^-1 y / 2 - log det K / 2 - n log(2 pi) / 2
//
// Dense O(n^3), meant for small n (tests, diagnostics); allocates in fit and predict.
//
//   ExactGp gp;
//   if (!gp.fit(kern, std::log(0.01), X, Y, n, 2, &err)) ...
//   gp.predict(x, mean, &var);
#pragma once
#include <string>
#include <vector>

#include "gp/rbf_kernel.h"

class ExactGp {
public:
    // X (n x kern.dim), Y (n x out_dim); false with *error if K + sn2 I is not positive definite
    bool fit(const RbfKernel& kern, double log_sn2, const double* X, const double* Y, int n,
             int out_dim, std::string* error);
    // summed over the output columns
    double log_marginal_likelihood() const { return lml_; }
    // mean (out_dim) and latent variance (without the noise) at x (dim)
    void predict(const double* x, double* mean, double* var_latent) const;

private:
    RbfKernel kern_;
    int n_ = 0, out_dim_ = 0;
    double lml_ = 0.0;
    std::vector<double> X_;       // (n x dim)
    std::vector<double> L_;       // (n x n) chol(K + sn2 I)
    std::vector<double> alpha_;   // (n x out_dim)
};
