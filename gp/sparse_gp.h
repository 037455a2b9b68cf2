// Sparse GP prior of HIDI (spec algorithm.md §3): SGPR with the Titsias bound, from the
// high-level input [state, final goal] to the relabeled subgoal, one output per goal dimension
// sharing one RBF kernel.
//
// fit() standardises the inputs (the standardiser is kept with the model, so queries are
// standardised the same way), picks the inducing inputs by k-means++ and a few Lloyd
// iterations, takes a few Adam steps on the log hyperparameters (log sf2, log ell, log sn2)
// maximising the bound, warm-started from the previous fit (hyperparameters and Adam moments)
// and projected onto bounds, and caches the posterior (L, LB, c and the prediction cache). If
// a Cholesky fails even with jitter escalation, or the bound is not finite, fit() returns false
// and the previous posterior and hyperparameters stay in place. Neither fit() nor predict()
// allocates after construction (except for error messages).
//
//   SparseGp gp(32, 2, 2048);                 // 32 inputs, 2 outputs, fits on <= 2048 pairs
//   if (!gp.fit(X, Y, n, rng, &err)) log(err);   // X (n x 32), Y (n x 2); keeps the old one
//   gp.predict(Xq, 128, mean, var);           // Xq (128 x 32) -> mean (128 x 2), var (128)
//
// Components, each usable alone: gp/rbf_kernel.h, gp/kmeans.h, gp/standardizer.h,
// gp/sgpr_bound.h (bound and gradient), gp/sgpr_posterior.h (cache, prediction, save/load).
#pragma once
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "core/rng.h"
#include "core/tensor_file.h"
#include "gp/kmeans.h"
#include "gp/rbf_kernel.h"
#include "gp/sgpr_bound.h"
#include "gp/sgpr_posterior.h"

// defaults marked choice are not fixed by the spec's sources
struct SparseGpConfig {
    int num_inducing = 64;          // M (choice)
    bool ard = false;               // one lengthscale per input; false = one shared (the paper's)
    int kmeans_iterations = 3;      // Lloyd iterations after the k-means++ seeding (choice)
    int adam_steps = 10;            // Adam steps per fit (choice)
    double adam_lr = 0.01;
    double adam_beta1 = 0.9, adam_beta2 = 0.999, adam_eps = 1e-8;
    double jitter = 1e-6;           // first jitter on Kuu's diagonal, relative to sf2 (choice)
    double jitter_max = 1e-2;       // the largest tried, relative to sf2 (choice)
    // bounds of the log hyperparameters; each Adam step is projected onto them
    double min_log_sn2 = std::log(1e-4), max_log_sn2 = std::log(1e4);
    double min_log_sf2 = std::log(1e-6), max_log_sf2 = std::log(1e6);
    double min_log_ell = std::log(1e-3), max_log_ell = std::log(1e3);
    // the first fit starts from sf2 = mean of y^2, ell = sqrt(inputs), sn2 = sf2 / 100 (choice)
};

class SparseGp {
public:
    // dim inputs, out_dim outputs, fits on up to max_points pairs; every buffer is sized here
    SparseGp(int dim, int out_dim, int max_points, const SparseGpConfig& config = SparseGpConfig());

    // X (n x dim) raw inputs, Y (n x out_dim) targets, 1 <= n <= max_points. False with *error
    // (and the previous posterior and hyperparameters kept) on failure.
    bool fit(const double* X, const double* Y, int n, Rng& rng, std::string* error);

    // X (B x dim) raw inputs -> mean (B x out_dim) and var (B): the latent variance, plus the
    // noise variance sn2 when with_noise (sigma*^2). Before the first fit: mean 0 and the prior
    // variance of the initial hyperparameters.
    void predict(const double* X, int B, double* mean, double* var, bool with_noise = true);

    bool fitted() const { return fitted_; }
    int dim() const { return dim_; }
    int out_dim() const { return out_dim_; }
    const SparseGpConfig& config() const { return config_; }
    // the hyperparameters the optimiser holds (those of the posterior after a successful fit)
    const RbfKernel& kernel() const { return kernel_; }
    double log_sn2() const { return log_sn2_; }
    // the bound of the posterior in use
    double last_bound() const { return last_bound_; }
    const SgprPosterior& posterior() const { return post_; }

    // entries under prefix: posterior/... (SgprPosterior::save), hyper (f64), adam_m, adam_v
    // (f64), state (i64: adam steps taken, fitted, initialised), last_bound (f64)
    void save(const std::string& prefix, TensorFileWriter* writer) const;
    // restores what save wrote for a model of the same sizes and kernel form; unchanged on error
    bool load(const TensorFile& file, const std::string& prefix, std::string* error);

private:
    // (log sf2, log ell..., log sn2) <-> the kernel and log_sn2_
    void get_params(double* theta) const;
    void set_params(const double* theta);
    void project(double* theta) const;
    void initialise_from(const double* Y, int n);

    int dim_, out_dim_, max_points_;
    SparseGpConfig config_;
    RbfKernel kernel_;
    double log_sn2_ = 0.0;
    bool initialised_ = false, fitted_ = false;
    double last_bound_ = 0.0;
    // Adam state over (log sf2, log ell..., log sn2)
    std::vector<double> adam_m_, adam_v_;
    int64_t adam_t_ = 0;
    // the posterior in use, and the one a fit builds
    SgprPosterior post_, next_;
    SgprBound bound_;
    KMeans kmeans_;
    SgprQueryWorkspace queries_;
    std::vector<double> x_std_;   // (max_points x dim) standardised inputs
    std::vector<double> z_;       // (M x dim) inducing inputs
    std::vector<double> theta_, grad_, saved_theta_, saved_m_, saved_v_;   // (num params)
};
