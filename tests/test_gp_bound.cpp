// SGPR bound: with the inducing inputs equal to the data it is the exact GP (bound = log
// marginal likelihood, same mean and variance); against a dense n x n evaluation of the
// collapsed bound log N(y | 0, Qff + sn2 I) - tr(Kff - Qff) / (2 sn2) for few inducing inputs;
// its analytic gradient against central finite differences (shared and ARD lengthscales); the
// fast batched prediction against the triangular-solve formulas.
#include "core/chol.h"
#include "core/rng.h"
#include "gp/exact_gp.h"
#include "gp/sgpr_bound.h"
#include "gp/sgpr_posterior.h"
#include "tests/check.h"

#include <cmath>
#include <string>
#include <vector>

namespace {

constexpr double kLog2Pi = 1.8378770664093454836;

struct Data {
    int n, dim, out;
    std::vector<double> X, Y;   // (n x dim), (n x out)
};

// inputs uniform in [-2, 2]^dim, outputs smooth functions of them plus noise
Data make_data(int n, int dim, int out, Rng& rng) {
    Data d{n, dim, out, std::vector<double>(size_t(n) * dim), std::vector<double>(size_t(n) * out)};
    for (double& x : d.X) x = 4.0 * rng.uniform_double() - 2.0;
    for (int i = 0; i < n; ++i) {
        const double* x = d.X.data() + i * dim;
        for (int g = 0; g < out; ++g) {
            double s = 0.0;
            for (int k = 0; k < dim; ++k) s += std::sin(1.3 * x[k] + 0.7 * g + 0.3 * k);
            d.Y[i * out + g] = s + 0.1 * rng.normal_double();
        }
    }
    return d;
}

// the bound by dense n x n matrices: log N(y | 0, Qff + sn2 I) - tr(Kff - Qff) / (2 sn2),
// Qff = Kfu (Kuu + jitter I)^-1 Kuf, summed over output columns
double dense_bound(const RbfKernel& kern, double log_sn2, double jitter, const Data& d,
                   const double* Z, int m) {
    const int n = d.n, dim = d.dim;
    const double sn2 = std::exp(log_sn2);
    std::vector<double> Kuu(size_t(m) * m), Kuf(size_t(m) * n), V(size_t(m) * n);
    for (int i = 0; i < m; ++i)
        for (int j = 0; j < m; ++j)
            Kuu[i * m + j] = kern.eval(Z + i * dim, Z + j * dim) + (i == j ? jitter : 0.0);
    for (int i = 0; i < m; ++i)
        for (int j = 0; j < n; ++j) Kuf[i * n + j] = kern.eval(Z + i * dim, d.X.data() + j * dim);
    CHECK(chol_factor(Kuu.data(), m, m) == -1);
    V = Kuf;
    tri_solve_l_mat(Kuu.data(), m, m, V.data(), n, n);   // V = L^-1 Kuf, Qff = V^T V
    std::vector<double> C(size_t(n) * n);
    double tr_diff = 0.0;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j <= i; ++j) {
            double q = 0.0;
            for (int k = 0; k < m; ++k) q += V[k * n + i] * V[k * n + j];
            C[i * n + j] = q + (i == j ? sn2 : 0.0);
            if (i == j) tr_diff += kern.eval(d.X.data() + i * dim, d.X.data() + i * dim) - q;
        }
    CHECK(chol_factor(C.data(), n, n) == -1);
    const double logdet = chol_logdet(C.data(), n, n);
    double total = 0.0;
    std::vector<double> y(static_cast<size_t>(n));
    for (int g = 0; g < d.out; ++g) {
        for (int i = 0; i < n; ++i) y[i] = d.Y[i * d.out + g];
        std::vector<double> a = y;
        chol_solve(C.data(), n, n, a.data());
        double quad = 0.0;
        for (int i = 0; i < n; ++i) quad += y[i] * a[i];
        total += -0.5 * quad - 0.5 * logdet - 0.5 * n * kLog2Pi - tr_diff / (2.0 * sn2);
    }
    return total;
}

// central differences of the bound against the analytic gradient, every parameter
void check_gradient(bool ard, Rng& rng) {
    const int n = 60, dim = 3, out = 2, m = 12;
    const Data d = make_data(n, dim, out, rng);
    std::vector<double> Z(size_t(m) * dim);
    for (double& z : Z) z = 4.0 * rng.uniform_double() - 2.0;
    RbfKernel kern(dim, ard, std::log(1.3), std::log(0.9));
    if (ard) {
        kern.log_ell[0] = std::log(0.7);
        kern.log_ell[2] = std::log(1.6);
    }
    const double log_sn2 = std::log(0.05);
    SgprBound bound;
    bound.reserve(n, m, dim, out);
    bound.set_data(d.X.data(), d.Y.data(), n);
    bound.set_inducing(Z.data(), m);
    SgprPosterior post;
    post.reserve(m, dim, out, ard);
    const int np = kern.num_params() + 1;
    std::vector<double> grad(static_cast<size_t>(np));
    double F = 0.0;
    std::string err;
    CHECK(bound.evaluate(kern, log_sn2, 1e-6, 1e-2, &post, &F, grad.data(), &err));
    // the value matches the dense evaluation of the collapsed bound
    CHECK_NEAR(F, dense_bound(kern, log_sn2, post.jitter, d, Z.data(), m), 1e-8 * std::fabs(F));
    const double h = 1e-5;
    for (int p = 0; p < np; ++p) {
        RbfKernel kp = kern, km = kern;
        double sp = log_sn2, sm = log_sn2;
        if (p == 0) {
            kp.log_sf2 += h;
            km.log_sf2 -= h;
        } else if (p < np - 1) {
            kp.log_ell[p - 1] += h;
            km.log_ell[p - 1] -= h;
        } else {
            sp += h;
            sm -= h;
        }
        double Fp = 0.0, Fm = 0.0;
        CHECK(bound.evaluate(kp, sp, 1e-6, 1e-2, &post, &Fp, nullptr, &err));
        CHECK(bound.evaluate(km, sm, 1e-6, 1e-2, &post, &Fm, nullptr, &err));
        const double fd = (Fp - Fm) / (2.0 * h);
        // central differences are exact to O(h^2 F''') plus rounding |F| eps / h
        CHECK_NEAR(grad[p], fd, 1e-6 * std::fmax(1.0, std::fabs(fd)) + 1e-7 * std::fabs(F));
    }
}

}  // namespace

int main() {
    Rng rng(77);

    // M = n, inducing inputs = data: the bound is the exact log marginal likelihood
    for (bool ard : {false, true}) {
        const int n = 40, dim = 2, out = 2;
        const Data d = make_data(n, dim, out, rng);
        RbfKernel kern(dim, ard, std::log(1.5), std::log(0.8));
        if (ard) kern.log_ell[1] = std::log(1.2);
        const double log_sn2 = std::log(0.04);
        ExactGp exact;
        std::string err;
        CHECK(exact.fit(kern, log_sn2, d.X.data(), d.Y.data(), n, out, &err));
        SgprBound bound;
        bound.reserve(n, n, dim, out);
        bound.set_data(d.X.data(), d.Y.data(), n);
        bound.set_inducing(d.X.data(), n);
        SgprPosterior post;
        post.reserve(n, dim, out, ard);
        double F = 0.0;
        // a tiny relative jitter: the difference it makes is of order n jitter sf2 / sn2
        CHECK(bound.evaluate(kern, log_sn2, 1e-12, 1e-6, &post, &F, nullptr, &err));
        CHECK(post.jitter <= 1e-9);
        const double lml = exact.log_marginal_likelihood();
        CHECK_NEAR(F, lml, 1e-9 * std::fabs(lml));
        // mean and latent variance at new points and at data points
        SgprQueryWorkspace ws;
        ws.reserve(n, dim, out);
        for (int q = 0; q < 20; ++q) {
            double x[2];
            if (q < 10) {
                x[0] = d.X[q * dim];
                x[1] = d.X[q * dim + 1];
            } else {
                x[0] = 5.0 * rng.uniform_double() - 2.5;
                x[1] = 5.0 * rng.uniform_double() - 2.5;
            }
            double me[2], ve = 0.0, ms[2], vs = 0.0;
            exact.predict(x, me, &ve);
            post.predict(x, 1, ms, &vs, false, &ws);
            CHECK_NEAR(ms[0], me[0], 1e-8);
            CHECK_NEAR(ms[1], me[1], 1e-8);
            CHECK_NEAR(vs, ve, 1e-8);
        }
    }

    // few inducing inputs: the fast bound equals the dense collapsed bound (checked inside),
    // and its gradient matches finite differences
    check_gradient(false, rng);
    check_gradient(true, rng);

    // fast batched prediction against the triangular-solve formulas, with a standardiser,
    // across a chunk boundary
    {
        const int n = 200, dim = 5, out = 3, m = 17, B = 150;
        const Data d = make_data(n, dim, out, rng);
        std::vector<double> Z(size_t(m) * dim);
        for (double& z : Z) z = 3.0 * rng.uniform_double() - 1.5;
        RbfKernel kern(dim, true, std::log(2.0), std::log(1.1));
        SgprBound bound;
        bound.reserve(n, m, dim, out);
        bound.set_data(d.X.data(), d.Y.data(), n);
        bound.set_inducing(Z.data(), m);
        SgprPosterior post;
        post.reserve(m, dim, out, true);
        double F = 0.0;
        std::string err;
        CHECK(bound.evaluate(kern, std::log(0.02), 1e-6, 1e-2, &post, &F, nullptr, &err));
        // the factors are lower triangular, zero above
        for (int i = 0; i < m; ++i)
            for (int j = i + 1; j < m; ++j)
                CHECK(post.L[i * m + j] == 0.0 && post.LB[i * m + j] == 0.0);
        // a raw-input standardiser in front of the model
        for (int k = 0; k < dim; ++k) {
            post.input.mean[k] = 0.3 * k - 0.5;
            post.input.std[k] = 0.5 + 0.25 * k;
        }
        post.build_cache();
        std::vector<double> Xq(size_t(B) * dim), mean(size_t(B) * out), var(static_cast<size_t>(B));
        for (double& x : Xq) x = 3.0 * rng.uniform_double() - 1.5;
        SgprQueryWorkspace ws;
        ws.reserve(m, dim, out);
        post.predict(Xq.data(), B, mean.data(), var.data(), true, &ws);
        for (int b = 0; b < B; ++b) {
            double mr[3], vr = 0.0;
            post.predict_reference(Xq.data() + b * dim, mr, &vr, true);
            for (int g = 0; g < out; ++g) CHECK_NEAR(mean[b * out + g], mr[g], 1e-9);
            CHECK_NEAR(var[b], vr, 1e-9);
            CHECK(var[b] >= std::exp(std::log(0.02)) * (1 - 1e-12));
        }
        // far from all data the prediction is the prior: mean 0, variance sf2 + sn2
        std::vector<double> far(static_cast<size_t>(dim), 1e3);
        double mf[3], vf = 0.0;
        post.predict(far.data(), 1, mf, &vf, true, &ws);
        CHECK(mf[0] == 0.0 && mf[1] == 0.0 && mf[2] == 0.0);
        CHECK_NEAR(vf, 2.0 + 0.02, 1e-12);
    }

    std::printf("gp bound ok\n");
    return 0;
}
