// SparseGp: standardise, choose inducing inputs, Adam on the bound, swap in the new posterior.
#include "gp/sparse_gp.h"

#include <algorithm>
#include <utility>

namespace {

bool fail(std::string* error, const std::string& message) {
    if (error) *error = message;
    return false;
}

double clamp(double x, double lo, double hi) { return x < lo ? lo : x > hi ? hi : x; }

}  // namespace

SparseGp::SparseGp(int dim, int out_dim, int max_points, const SparseGpConfig& config)
    : dim_(dim), out_dim_(out_dim), max_points_(max_points), config_(config),
      kernel_(dim, config.ard) {
    const int max_m = std::min(config.num_inducing, max_points);
    const size_t np = size_t(kernel_.num_params() + 1);
    adam_m_.assign(np, 0.0);
    adam_v_.assign(np, 0.0);
    post_.reserve(max_m, dim, out_dim, config.ard);
    next_.reserve(max_m, dim, out_dim, config.ard);
    bound_.reserve(max_points, max_m, dim, out_dim);
    kmeans_.reserve(max_points, max_m, dim);
    queries_.reserve(max_m, dim, out_dim);
    x_std_.resize(size_t(max_points) * dim);
    z_.resize(size_t(max_m) * dim);
    theta_.resize(np);
    grad_.resize(np);
    saved_theta_.resize(np);
    saved_m_.resize(np);
    saved_v_.resize(np);
}

void SparseGp::get_params(double* theta) const {
    theta[0] = kernel_.log_sf2;
    for (int l = 0; l < kernel_.num_lengthscales(); ++l) theta[1 + l] = kernel_.log_ell[l];
    theta[kernel_.num_params()] = log_sn2_;
}

void SparseGp::set_params(const double* theta) {
    kernel_.log_sf2 = theta[0];
    for (int l = 0; l < kernel_.num_lengthscales(); ++l) kernel_.log_ell[l] = theta[1 + l];
    log_sn2_ = theta[kernel_.num_params()];
}

void SparseGp::project(double* theta) const {
    const int np = kernel_.num_params();
    theta[0] = clamp(theta[0], config_.min_log_sf2, config_.max_log_sf2);
    for (int l = 1; l < np; ++l)
        theta[l] = clamp(theta[l], config_.min_log_ell, config_.max_log_ell);
    theta[np] = clamp(theta[np], config_.min_log_sn2, config_.max_log_sn2);
}

void SparseGp::initialise_from(const double* Y, int n) {
    double y_sq = 0.0;
    for (int i = 0; i < n * out_dim_; ++i) y_sq += Y[i] * Y[i];
    const double sf2 = std::max(y_sq / (double(n) * out_dim_), 1e-6);
    theta_[0] = std::log(sf2);
    const double log_ell = 0.5 * std::log(double(dim_));
    for (int l = 0; l < kernel_.num_lengthscales(); ++l) theta_[1 + l] = log_ell;
    theta_[kernel_.num_params()] = std::log(sf2 / 100.0);
    project(theta_.data());
    set_params(theta_.data());
    initialised_ = true;
}

bool SparseGp::fit(const double* X, const double* Y, int n, Rng& rng, std::string* error) {
    if (n < 1 || n > max_points_)
        return fail(error, "sparse GP: fit wants 1 to " + std::to_string(max_points_) +
                               " points, got " + std::to_string(n));
    // standardise the inputs; the new posterior keeps this standardiser
    next_.input.fit(X, n, dim_);
    next_.input.apply(X, n, x_std_.data());
    // inducing inputs: k-means++ seeding, then Lloyd
    const int m_wanted = std::min(next_.max_m, n);
    const int m = kmeans_.seed(x_std_.data(), n, m_wanted, rng, z_.data(), nullptr);
    kmeans_.refine(x_std_.data(), n, m, config_.kmeans_iterations, z_.data());
    bound_.set_data(x_std_.data(), Y, n);
    bound_.set_inducing(z_.data(), m);

    // Adam ascent on the bound from the current hyperparameters (from the data on the first
    // fit); everything the optimiser holds is restored on failure
    const int np = kernel_.num_params() + 1;
    get_params(saved_theta_.data());
    saved_m_ = adam_m_;
    saved_v_ = adam_v_;
    const int64_t saved_t = adam_t_;
    const bool was_initialised = initialised_;
    const auto restore = [&](const std::string& why) {
        set_params(saved_theta_.data());
        adam_m_ = saved_m_;
        adam_v_ = saved_v_;
        adam_t_ = saved_t;
        initialised_ = was_initialised;
        return fail(error, why);
    };
    if (!initialised_) initialise_from(Y, n);
    double F = 0.0;
    std::string why;
    for (int step = 0; step < config_.adam_steps; ++step) {
        if (!bound_.evaluate(kernel_, log_sn2_, config_.jitter, config_.jitter_max, &next_, &F,
                             grad_.data(), &why))
            return restore(why);
        get_params(theta_.data());
        ++adam_t_;
        const double c1 = 1.0 - std::pow(config_.adam_beta1, double(adam_t_));
        const double c2 = 1.0 - std::pow(config_.adam_beta2, double(adam_t_));
        for (int p = 0; p < np; ++p) {
            const double g = grad_[p];
            adam_m_[p] = config_.adam_beta1 * adam_m_[p] + (1.0 - config_.adam_beta1) * g;
            adam_v_[p] = config_.adam_beta2 * adam_v_[p] + (1.0 - config_.adam_beta2) * g * g;
            const double m_hat = adam_m_[p] / c1, v_hat = adam_v_[p] / c2;
            // ascent: the bound is maximised
            theta_[p] += config_.adam_lr * m_hat / (std::sqrt(v_hat) + config_.adam_eps);
        }
        project(theta_.data());
        set_params(theta_.data());
    }
    // the posterior at the final hyperparameters
    if (!bound_.evaluate(kernel_, log_sn2_, config_.jitter, config_.jitter_max, &next_, &F,
                         nullptr, &why))
        return restore(why);
    std::swap(post_, next_);
    fitted_ = true;
    last_bound_ = F;
    return true;
}

void SparseGp::predict(const double* X, int B, double* mean, double* var, bool with_noise) {
    post_.predict(X, B, mean, var, with_noise, &queries_);
}

void SparseGp::save(const std::string& prefix, TensorFileWriter* writer) const {
    const uint64_t np = uint64_t(kernel_.num_params() + 1);
    std::vector<double> theta(np);
    get_params(theta.data());
    post_.save(prefix + "/posterior", writer);
    writer->add_f64(prefix + "/hyper", theta.data(), {np});
    writer->add_f64(prefix + "/adam_m", adam_m_.data(), {np});
    writer->add_f64(prefix + "/adam_v", adam_v_.data(), {np});
    const int64_t state[3] = {adam_t_, fitted_ ? 1 : 0, initialised_ ? 1 : 0};
    writer->add_i64(prefix + "/state", state, {3});
    writer->add_f64(prefix + "/last_bound", &last_bound_, {});
}

bool SparseGp::load(const TensorFile& file, const std::string& prefix, std::string* error) {
    const uint64_t np = uint64_t(kernel_.num_params() + 1);
    std::vector<double> theta(np), m(np), v(np);
    int64_t state[3] = {0, 0, 0};
    double bound = 0.0;
    if (!file.read_f64(prefix + "/hyper", theta.data(), {np}, error) ||
        !file.read_f64(prefix + "/adam_m", m.data(), {np}, error) ||
        !file.read_f64(prefix + "/adam_v", v.data(), {np}, error) ||
        !file.read_i64(prefix + "/state", state, {3}, error) ||
        !file.read_f64(prefix + "/last_bound", &bound, {}, error))
        return false;
    // the posterior last: it is the only part that can still fail, and leaves itself unchanged
    if (!post_.load(file, prefix + "/posterior", error)) return false;
    set_params(theta.data());
    adam_m_ = m;
    adam_v_ = v;
    adam_t_ = state[0];
    fitted_ = state[1] != 0;
    initialised_ = state[2] != 0;
    last_bound_ = bound;
    return true;
}
