// SGPR posterior: prediction cache, batched and reference prediction, save and load.
#include "gp/sgpr_posterior.h"

#include <algorithm>
#include <cmath>

#include "core/chol.h"
#include "gp/dense.h"

void SgprQueryWorkspace::reserve(int max_m, int dim, int out_dim) {
    queries.reserve(kChunk, dim);
    k_star.resize(size_t(kChunk) * max_m);
    product.resize(size_t(kChunk) * u_width(max_m, out_dim));
}

void SgprPosterior::reserve(int max_m_, int dim_, int out_dim_, bool ard) {
    dim = dim_;
    out_dim = out_dim_;
    max_m = max_m_;
    m = 0;
    kernel = RbfKernel(dim_, ard);
    log_sn2 = 0.0;
    jitter = 0.0;
    input.set_identity(dim_);
    const size_t mm = size_t(max_m_) * max_m_;
    Z.resize(size_t(max_m_) * dim_);
    L.resize(mm);
    LB.resize(mm);
    c.resize(size_t(max_m_) * out_dim_);
    alpha.resize(size_t(max_m_) * out_dim_);
    Linv.resize(mm);
    Q.resize(mm);
    U.resize(size_t(max_m_) * u_width(max_m_, out_dim_));
    query_scale.resize(size_t(dim_));
    inducing.reserve(max_m_, dim_);
    work.resize(mm);
    build_cache();
}

void SgprPosterior::build_cache() {
    const int G = out_dim, w = u_width(m, G);
    // inducing inputs over the lengthscales; queries map straight from raw inputs
    kernel.inverse_lengthscales(query_scale.data());
    inducing.set(Z.data(), m, nullptr, query_scale.data());
    for (int d = 0; d < dim; ++d) query_scale[d] /= input.std[d];
    // alpha = L^-T LB^-T c
    for (int i = 0; i < m * G; ++i) alpha[i] = c[i];
    tri_solve_lt_mat(LB.data(), m, m, alpha.data(), G, G);
    tri_solve_lt_mat(L.data(), m, m, alpha.data(), G, G);
    // Linv = L^-1 and work = LB^-1 L^-1
    for (int i = 0; i < m; ++i)
        for (int j = 0; j < m; ++j) Linv[i * m + j] = i == j ? 1.0 : 0.0;
    tri_solve_l_mat(L.data(), m, m, Linv.data(), m, m);
    for (int i = 0; i < m * m; ++i) work[i] = Linv[i];
    tri_solve_l_mat(LB.data(), m, m, work.data(), m, m);
    // Q = Linv^T Linv - work^T work (the second product staged in U)
    dgemm_tn(m, m, m, Linv.data(), m, Linv.data(), m, Q.data(), m, false);
    dgemm_tn(m, m, m, work.data(), m, work.data(), m, U.data(), w, false);
    for (int i = 0; i < m; ++i)
        for (int j = 0; j < m; ++j) Q[i * m + j] -= U[i * w + j];
    // U = [Q on and above the diagonal, off-diagonal doubled | alpha | 0]:
    // k^T Q k = k^T U[:, :m] k
    for (int i = 0; i < m; ++i) {
        double* u = U.data() + i * w;
        for (int j = 0; j < m; ++j) u[j] = j < i ? 0.0 : j == i ? Q[i * m + j] : 2.0 * Q[i * m + j];
        for (int g = 0; g < G; ++g) u[m + g] = alpha[i * G + g];
        for (int j = m + G; j < w; ++j) u[j] = 0.0;
    }
}

void SgprPosterior::predict(const double* X, int B, double* mean, double* var, bool with_noise,
                            SgprQueryWorkspace* ws) const {
    const int G = out_dim, w = u_width(m, G);
    const double sf2 = kernel.sf2();
    const double noise = with_noise ? std::exp(log_sn2) : 0.0;
    for (int b0 = 0; b0 < B; b0 += SgprQueryWorkspace::kChunk) {
        const int nb = B - b0 < SgprQueryWorkspace::kChunk ? B - b0 : SgprQueryWorkspace::kChunk;
        // kernel rows of the chunk against the inducing inputs, then [k^T Q-part | means | 0]
        ws->queries.set_rows(X + size_t(b0) * dim, nb, input.mean.data(), query_scale.data());
        double* k_star = ws->k_star.data();
        double* product = ws->product.data();
        rbf_block(sf2, ws->queries, inducing, k_star, m);
        dgemm_nn_upper(nb, w, m, k_star, m, U.data(), w, product, w, false);
        // k^T Q k into var, then the latent variance (clamped) plus the noise
        ddot_rows(nb, m, k_star, m, product, w, var + b0);
        for (int r = 0; r < nb; ++r) {
            const double latent = sf2 - var[b0 + r];
            var[b0 + r] = (latent > 0.0 ? latent : 0.0) + noise;
            for (int g = 0; g < G; ++g) mean[(b0 + r) * G + g] = product[r * w + m + g];
        }
    }
}

void SgprPosterior::predict_reference(const double* x, double* mean, double* var,
                                      bool with_noise) const {
    const int G = out_dim;
    std::vector<double> xs(static_cast<size_t>(dim)), v1(static_cast<size_t>(m));
    input.apply(x, 1, xs.data());
    for (int i = 0; i < m; ++i) v1[i] = kernel.eval(Z.data() + i * dim, xs.data());
    // v1 = L^-1 k*, v2 = LB^-1 v1
    tri_solve_l(L.data(), m, m, v1.data());
    std::vector<double> v2 = v1;
    tri_solve_l(LB.data(), m, m, v2.data());
    double n1 = 0.0, n2 = 0.0;
    for (int i = 0; i < m; ++i) {
        n1 += v1[i] * v1[i];
        n2 += v2[i] * v2[i];
    }
    for (int g = 0; g < G; ++g) {
        double s = 0.0;
        for (int i = 0; i < m; ++i) s += v2[i] * c[i * G + g];
        mean[g] = s;
    }
    const double latent = kernel.eval(xs.data(), xs.data()) - n1 + n2;
    *var = (latent > 0.0 ? latent : 0.0) + (with_noise ? std::exp(log_sn2) : 0.0);
}

void SgprPosterior::save(const std::string& prefix, TensorFileWriter* writer) const {
    const uint64_t d = uint64_t(dim), g = uint64_t(out_dim), mm = uint64_t(m);
    const int64_t meta[4] = {dim, out_dim, m, kernel.ard ? 1 : 0};
    writer->add_i64(prefix + "/meta", meta, {4});
    std::vector<double> hyper;
    hyper.push_back(kernel.log_sf2);
    hyper.insert(hyper.end(), kernel.log_ell.begin(), kernel.log_ell.end());
    hyper.push_back(log_sn2);
    hyper.push_back(jitter);
    writer->add_f64(prefix + "/hyper", hyper.data(), {uint64_t(hyper.size())});
    writer->add_f64(prefix + "/input_mean", input.mean.data(), {d});
    writer->add_f64(prefix + "/input_std", input.std.data(), {d});
    writer->add_f64(prefix + "/Z", Z.data(), {mm, d});
    writer->add_f64(prefix + "/L", L.data(), {mm, mm});
    writer->add_f64(prefix + "/LB", LB.data(), {mm, mm});
    writer->add_f64(prefix + "/c", c.data(), {mm, g});
}

bool SgprPosterior::load(const TensorFile& file, const std::string& prefix, std::string* error) {
    int64_t meta[4] = {0, 0, 0, 0};
    if (!file.read_i64(prefix + "/meta", meta, {4}, error)) return false;
    const int64_t ard = kernel.ard ? 1 : 0;
    if (meta[0] != dim || meta[1] != out_dim || meta[2] < 0 || meta[2] > max_m || meta[3] != ard) {
        if (error)
            *error = prefix + "/meta: stored posterior has dim " + std::to_string(meta[0]) +
                     ", outputs " + std::to_string(meta[1]) + ", inducing " +
                     std::to_string(meta[2]) + ", ard " + std::to_string(meta[3]) +
                     "; this model has dim " + std::to_string(dim) + ", outputs " +
                     std::to_string(out_dim) + ", at most " + std::to_string(max_m) +
                     " inducing, ard " + std::to_string(ard);
        return false;
    }
    const uint64_t d = uint64_t(dim), g = uint64_t(out_dim), mm = uint64_t(meta[2]);
    // everything into temporaries first, so a failure leaves the posterior as it was
    std::vector<double> hyper(size_t(kernel.num_params() + 2)), mean(d), sd(d), z(mm * d),
        l(mm * mm), lb(mm * mm), cc(mm * g);
    if (!file.read_f64(prefix + "/hyper", hyper.data(), {uint64_t(hyper.size())}, error) ||
        !file.read_f64(prefix + "/input_mean", mean.data(), {d}, error) ||
        !file.read_f64(prefix + "/input_std", sd.data(), {d}, error) ||
        !file.read_f64(prefix + "/Z", z.data(), {mm, d}, error) ||
        !file.read_f64(prefix + "/L", l.data(), {mm, mm}, error) ||
        !file.read_f64(prefix + "/LB", lb.data(), {mm, mm}, error) ||
        !file.read_f64(prefix + "/c", cc.data(), {mm, g}, error))
        return false;
    m = int(mm);
    kernel.log_sf2 = hyper[0];
    for (int i = 0; i < kernel.num_lengthscales(); ++i) kernel.log_ell[i] = hyper[1 + i];
    log_sn2 = hyper[hyper.size() - 2];
    jitter = hyper[hyper.size() - 1];
    input.mean = mean;
    input.std = sd;
    std::copy(z.begin(), z.end(), Z.begin());
    std::copy(l.begin(), l.end(), L.begin());
    std::copy(lb.begin(), lb.end(), LB.begin());
    std::copy(cc.begin(), cc.end(), c.begin());
    build_cache();
    return true;
}
