// The Titsias variational bound of SGPR (spec algorithm.md §3) on fixed, standardised data and
// fixed inducing inputs, with its analytic gradient w.r.t. the log hyperparameters.
//
//   L = chol(Kuu + jitter I),  A = L^-1 Kuf / sn,  LB = chol(I + A A^T),  c = LB^-1 A y / sn
//   F = sum over output columns y of
//       -n/2 log 2pi - sum log diag LB - n/2 log sn^2 - |y|^2 / (2 sn^2) + |c|^2 / 2
//       - (tr Kff / sn^2 - tr A A^T) / 2
//
// jitter = jitter_rel * sf2 (relative, so it scales with the kernel and its derivative w.r.t.
// log sf2 is part of the gradient), escalated 10x per failed factorisation up to
// jitter_max_rel * sf2. The gradient is w.r.t. (log sf2, log ell_l..., log sn2) only; the
// inducing inputs are fixed. Writing K_P = Kuu + Kuf Kfu / sn^2, Q = Kuu^-1 - K_P^-1,
// alpha = K_P^-1 Kuf Y / sn^2 (the posterior's), G outputs:
//   dF/dKuu = (G Q - alpha alpha^T) / 2 - G/2 L^-T A A^T L^-1
//   dF/dKuf = (G Q - alpha alpha^T) Kuf / sn^2 + alpha Y^T / sn^2
//   dF/dlog sn^2 = [G (M - tr B^-1) - n G + |Y|^2 / sn^2 + sum_g e_g^T A A^T e_g - 2 |c|^2
//                   + G tr Kff / sn^2 - G tr A A^T] / 2,   B = I + A A^T, e = LB^-T c
// pushed through the kernel blocks by rbf_block_grad. Everything is sized once by reserve.
//
//   SgprBound bound;
//   bound.reserve(2048, 64, 30, 2);
//   bound.set_data(Xstd, Y, n);  bound.set_inducing(Z, m);
//   double F, grad[3];
//   if (!bound.evaluate(kern, log_sn2, 1e-6, 1e-2, &post, &F, grad, &err)) ...
#pragma once
#include <string>
#include <vector>

#include "gp/rbf_kernel.h"
#include "gp/sgpr_posterior.h"

class SgprBound {
public:
    // data points per panel of A: each panel is solved and multiplied while it is in cache
    static constexpr int kPanel = 64;

    void reserve(int max_n, int max_m, int dim, int out_dim);
    // X (n x dim) standardised inputs and Y (n x out_dim) targets, copied; n <= max_n
    void set_data(const double* X, const double* Y, int n);
    // Z (m x dim) standardised inducing inputs, copied; m <= max_m
    void set_inducing(const double* Z, int m);

    int n() const { return n_; }
    int m() const { return m_; }

    // F at (kern, log_sn2) into *bound and, when grad is non-null, dF/d(log sf2, log ell...,
    // log sn2) into grad (kern.num_params() + 1). Writes the posterior of these hyperparameters
    // into post (reserved for max_m, dim, out_dim and the kernel's form; its input standardiser
    // is left as it is). False with *error if Kuu + jitter I cannot be factored up to the
    // maximum jitter, or the bound is not finite (post is then incomplete).
    bool evaluate(const RbfKernel& kern, double log_sn2, double jitter_rel, double jitter_max_rel,
                  SgprPosterior* post, double* bound, double* grad, std::string* error);

private:
    // rows of n values (Kuf, Hf, the transposed inputs) have leading dimension ldn_ >= n, padded
    // so that consecutive rows do not fall in the same cache sets
    int max_n_ = 0, max_m_ = 0, dim_ = 0, out_dim_ = 0, n_ = 0, m_ = 0, ldn_ = 0;
    double y_sq_ = 0.0;              // |Y|^2
    std::vector<double> Xt_;         // (dim x n, ldn) standardised inputs, transposed
    std::vector<double> Y_;          // (n x out_dim) targets
    std::vector<double> Yt_;         // (out_dim x n) targets, transposed
    std::vector<double> Z_;          // (m x dim)
    std::vector<double> inv_ell_;    // (dim)
    ScaledPoints xs_, zs_;           // X / ell, Z / ell
    std::vector<double> Kuu_;        // (m x m) kernel only, without jitter
    std::vector<double> Kuf_;        // (m x n, ldn)
    std::vector<double> Hf_;         // (m x n, ldn) dF/dKuf (.) Kuf
    std::vector<double> panel_;      // (m x kPanel) one panel of A = L^-1 Kuf / sn
    std::vector<double> panel_t_;    // (kPanel x wy) that panel transposed, Y beside, zeros after
    std::vector<double> AAy_;        // (m x wy) A [A^T | Y | 0], upper part; wy = m + out_dim
                                     // rounded up to a multiple of 8 (whole vectors)
    std::vector<double> AAt_;        // (m x m)
    std::vector<double> Ay_;         // (m x out_dim) A Y
    std::vector<double> S_;          // (m x m) G Q - alpha alpha^T
    std::vector<double> T_;          // (m x m) products for L^-T A A^T L^-1, then dF/dKuu (.) Kuu
    std::vector<double> T2_;         // (m x m)
    std::vector<double> LBinv_;      // (m x m)
    std::vector<double> e_;          // (m x out_dim) LB^-T c
    std::vector<double> AAt_e_;      // (m x out_dim) A A^T e
    std::vector<double> work_;       // rbf_block_grad scratch: m * dim + m + 2 * max(n, m)
};
