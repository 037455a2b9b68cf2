// SGPR bound, posterior factors and the bound's gradient.
#include "gp/sgpr_bound.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/chol.h"
#include "gp/dense.h"

namespace {

constexpr double kLog2Pi = 1.8378770664093454836;

// zero the strict upper triangle of a factor A (m x m) (where chol_factor leaves its transpose),
// so the posterior's factors are lower triangular as documented
void zero_upper(double* A, int m) {
    for (int i = 0; i < m; ++i)
        for (int j = i + 1; j < m; ++j) A[i * m + j] = 0.0;
}

// a leading dimension for rows of n doubles: a multiple of 8 plus 8, so that rows are never a
// multiple of 4096 bytes apart
int padded_ld(int n) { return (n + 7) / 8 * 8 + 8; }

// the width of [A^T | Y]: m + out_dim, rounded up to whole vectors of 8
int augmented_width(int m, int out_dim) { return (m + out_dim + 7) / 8 * 8; }

// dst (w x m, ldd) = src (m x w, lds) transposed, in blocks of 8 x 8 (whole blocks with fixed
// loop bounds)
void transpose_panel(const double* src, int lds, int m, int w, double* dst, int ldd) {
    for (int i0 = 0; i0 < m; i0 += 8)
        for (int j0 = 0; j0 < w; j0 += 8) {
            const double* s = src + i0 * lds + j0;
            double* d = dst + j0 * ldd + i0;
            if (i0 + 8 <= m && j0 + 8 <= w) {
                for (int j = 0; j < 8; ++j)
                    for (int i = 0; i < 8; ++i) d[j * ldd + i] = s[i * lds + j];
                continue;
            }
            const int ni = m - i0 < 8 ? m - i0 : 8, nj = w - j0 < 8 ? w - j0 : 8;
            for (int j = 0; j < nj; ++j)
                for (int i = 0; i < ni; ++i) d[j * ldd + i] = s[i * lds + j];
        }
}

bool fail(std::string* error, const std::string& message) {
    if (error) *error = message;
    return false;
}

}  // namespace

void SgprBound::reserve(int max_n, int max_m, int dim, int out_dim) {
    max_n_ = max_n;
    max_m_ = max_m;
    dim_ = dim;
    out_dim_ = out_dim;
    n_ = m_ = 0;
    const size_t mm = size_t(max_m) * max_m, mn = size_t(max_m) * padded_ld(max_n);
    Xt_.resize(size_t(dim) * padded_ld(max_n));
    Y_.resize(size_t(max_n) * out_dim);
    Yt_.resize(size_t(out_dim) * max_n);
    Z_.resize(size_t(max_m) * dim);
    inv_ell_.resize(size_t(dim));
    xs_.reserve(max_n, dim, padded_ld(max_n));
    zs_.reserve(max_m, dim);
    Kuu_.resize(mm);
    Kuf_.resize(mn);
    Hf_.resize(mn);
    panel_.resize(size_t(max_m) * kPanel);
    panel_t_.assign(size_t(kPanel) * augmented_width(max_m, out_dim), 0.0);
    AAy_.resize(size_t(max_m) * augmented_width(max_m, out_dim));
    AAt_.resize(mm);
    Ay_.resize(size_t(max_m) * out_dim);
    S_.resize(mm);
    T_.resize(mm);
    T2_.resize(mm);
    LBinv_.resize(mm);
    e_.resize(size_t(max_m) * out_dim);
    AAt_e_.resize(size_t(max_m) * out_dim);
    work_.resize(size_t(max_m) * dim + max_m + 2 * size_t(std::max(max_n, max_m)));
}

void SgprBound::set_data(const double* X, const double* Y, int n) {
    n_ = n;
    ldn_ = padded_ld(n);
    for (int i = 0; i < n; ++i)
        for (int d = 0; d < dim_; ++d) Xt_[d * ldn_ + i] = X[i * dim_ + d];
    y_sq_ = 0.0;
    for (int i = 0; i < n; ++i)
        for (int g = 0; g < out_dim_; ++g) {
            const double y = Y[i * out_dim_ + g];
            Y_[i * out_dim_ + g] = y;
            Yt_[g * n + i] = y;
            y_sq_ += y * y;
        }
}

void SgprBound::set_inducing(const double* Z, int m) {
    m_ = m;
    std::copy(Z, Z + size_t(m) * dim_, Z_.begin());
}

bool SgprBound::evaluate(const RbfKernel& kern, double log_sn2, double jitter_rel,
                         double jitter_max_rel, SgprPosterior* post, double* bound, double* grad,
                         std::string* error) {
    const int n = n_, m = m_, G = out_dim_, ldn = ldn_;
    const double Gd = double(G);
    const double sf2 = kern.sf2(), sn2 = std::exp(log_sn2), inv_sn = 1.0 / std::sqrt(sn2);
    double* L = post->L.data();
    double* LB = post->LB.data();
    double* c = post->c.data();
    const double* Kuf = Kuf_.data();

    // kernel blocks on the inputs over the lengthscales
    kern.inverse_lengthscales(inv_ell_.data());
    xs_.set_cols(Xt_.data(), ldn, n, inv_ell_.data());
    zs_.set(Z_.data(), m, nullptr, inv_ell_.data());
    rbf_block(sf2, zs_, zs_, Kuu_.data(), m);
    rbf_block(sf2, zs_, xs_, Kuf_.data(), ldn);

    // L = chol(Kuu + jitter I)
    CholJitterInfo info;
    std::string why;
    if (!chol_factor_jitter(Kuu_.data(), m, m, L, m, jitter_rel * sf2, jitter_max_rel * sf2,
                            &info, &why))
        return fail(error, "sparse GP: Kuu + jitter I: " + why);
    zero_upper(L, m);

    // A = L^-1 Kuf / sn one panel of data points at a time, each panel's terms of A A^T and A Y
    // added to AAy = A [A^T | Y] while it is in cache (A itself is not kept). Every element of
    // AAy is one fma chain over the data points in order, whatever the panels.
    const int wy = augmented_width(m, G);
    double* AAy = AAy_.data();
    double* pt = panel_t_.data();
    for (int i = 0; i < m * wy; ++i) AAy[i] = 0.0;
    for (int j = 0; j < kPanel; ++j)
        for (int i = m + G; i < wy; ++i) pt[j * wy + i] = 0.0;
    for (int c0 = 0; c0 < n; c0 += kPanel) {
        const int w = n - c0 < kPanel ? n - c0 : kPanel;
        tri_solve_l_mat_from(L, m, m, inv_sn, Kuf + c0, ldn, panel_.data(), w, kPanel);
        transpose_panel(panel_.data(), kPanel, m, w, pt, wy);
        for (int j = 0; j < w; ++j)
            for (int g = 0; g < G; ++g) pt[j * wy + m + g] = Y_[(c0 + j) * G + g];
        dgemm_tn_upper(m, wy, w, pt, wy, pt, wy, AAy, wy, true);
    }
    for (int i = 0; i < m; ++i) {
        for (int j = 0; j < m; ++j) AAt_[i * m + j] = j >= i ? AAy[i * wy + j] : AAy[j * wy + i];
        for (int g = 0; g < G; ++g) Ay_[i * G + g] = AAy[i * wy + m + g];
    }

    // LB = chol(I + A A^T)
    for (int i = 0; i < m; ++i)
        for (int j = 0; j <= i; ++j) LB[i * m + j] = AAt_[i * m + j] + (i == j ? 1.0 : 0.0);
    double pivot = 0.0;
    const int failed = chol_factor(LB, m, m, &pivot);
    if (failed >= 0) {
        char buf[160];
        std::snprintf(buf, sizeof buf,
                      "sparse GP: I + A A^T: cholesky failed: pivot %d of %d is %.6g "
                      "(non-finite data?)", failed, m, pivot);
        return fail(error, buf);
    }
    zero_upper(LB, m);

    // c = LB^-1 A Y / sn
    for (int i = 0; i < m * G; ++i) c[i] = Ay_[i] * inv_sn;
    tri_solve_l_mat(LB, m, m, c, G, G);

    // the bound, every column's terms summed
    double tr_AAt = 0.0, sum_log_lb = 0.0, c_sq = 0.0;
    for (int i = 0; i < m; ++i) {
        tr_AAt += AAt_[i * m + i];
        sum_log_lb += std::log(LB[i * m + i]);
    }
    for (int i = 0; i < m * G; ++i) c_sq += c[i] * c[i];
    const double F = -0.5 * n * Gd * kLog2Pi - Gd * sum_log_lb - 0.5 * n * Gd * log_sn2 -
                     y_sq_ / (2.0 * sn2) + 0.5 * c_sq - 0.5 * Gd * (n * sf2 / sn2 - tr_AAt);
    if (!std::isfinite(F)) return fail(error, "sparse GP: the bound is not finite");

    // the posterior of these hyperparameters
    post->kernel = kern;
    post->log_sn2 = log_sn2;
    post->jitter = info.jitter;
    post->m = m;
    std::copy(Z_.begin(), Z_.begin() + size_t(m) * dim_, post->Z.begin());
    post->build_cache();
    *bound = F;
    if (!grad) return true;

    const double* alpha = post->alpha.data();
    const double* Q = post->Q.data();
    const double* Linv = post->Linv.data();
    double* S = S_.data();
    double* T = T_.data();

    // S = G Q - alpha alpha^T
    for (int i = 0; i < m; ++i)
        for (int j = 0; j < m; ++j) {
            double aa = 0.0;
            for (int g = 0; g < G; ++g) aa += alpha[i * G + g] * alpha[j * G + g];
            S[i * m + j] = Gd * Q[i * m + j] - aa;
        }
    // T = L^-T A A^T L^-1, then dF/dKuu (.) Kuu in its place (and the trace of dF/dKuu)
    dgemm_nn(m, m, m, AAt_.data(), m, Linv, m, T2_.data(), m, false);
    dgemm_tn(m, m, m, Linv, m, T2_.data(), m, T, m, false);
    double tr_dKuu = 0.0;
    for (int i = 0; i < m; ++i)
        for (int j = 0; j < m; ++j) {
            const double d = 0.5 * S[i * m + j] - 0.5 * Gd * T[i * m + j];
            if (i == j) tr_dKuu += d;
            T[i * m + j] = d * Kuu_[i * m + j];
        }
    // dF/dKuf (.) Kuf = (S Kuf + alpha Y^T) / sn^2 (.) Kuf
    double* Hf = Hf_.data();
    dgemm_nn(m, n, m, S, m, Kuf, ldn, Hf, ldn, false);
    dgemm_nn(m, n, G, alpha, G, Yt_.data(), n, Hf, ldn, true);
    const double inv_sn2 = 1.0 / sn2;
    for (int i = 0; i < m; ++i)
        for (int j = 0; j < n; ++j) Hf[i * ldn + j] *= inv_sn2 * Kuf[i * ldn + j];

    // kernel hyperparameters through both blocks; the jitter scales with sf2; tr Kff = n sf2
    const int np = kern.num_params();
    for (int p = 0; p <= np; ++p) grad[p] = 0.0;
    rbf_block_grad(kern, Hf, ldn, zs_, xs_, grad, work_.data());
    rbf_block_grad(kern, T, m, zs_, zs_, grad, work_.data());
    grad[0] += info.jitter * tr_dKuu - 0.5 * Gd * n * sf2 / sn2;

    // log sn2: tr B^-1 = |LB^-1|_F^2 and e^T A A^T e with e = LB^-T c
    double* LBinv = LBinv_.data();
    for (int i = 0; i < m; ++i)
        for (int j = 0; j < m; ++j) LBinv[i * m + j] = i == j ? 1.0 : 0.0;
    tri_solve_l_mat(LB, m, m, LBinv, m, m);
    double tr_Binv = 0.0;
    for (int i = 0; i < m * m; ++i) tr_Binv += LBinv[i] * LBinv[i];
    for (int i = 0; i < m * G; ++i) e_[i] = c[i];
    tri_solve_lt_mat(LB, m, m, e_.data(), G, G);
    dgemm_nn(m, G, m, AAt_.data(), m, e_.data(), G, AAt_e_.data(), G, false);
    double eAe = 0.0;
    for (int i = 0; i < m * G; ++i) eAe += e_[i] * AAt_e_[i];
    grad[np] = 0.5 * (Gd * (m - tr_Binv) - n * Gd + y_sq_ / sn2 + eAe - 2.0 * c_sq +
                      Gd * n * sf2 / sn2 - Gd * tr_AAt);
    for (int p = 0; p <= np; ++p)
        if (!std::isfinite(grad[p]))
            return fail(error, "sparse GP: the bound's gradient is not finite");
    return true;
}
