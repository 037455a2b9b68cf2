// RBF kernel: exp_minus against libm, the fast block against the direct kernel (shared and ARD
// lengthscales, shifted and scaled points), the block gradient against direct sums and against
// central differences of a weighted kernel sum, the two ScaledPoints layouts against each other,
// and the exact GP on one point against its closed form.
#include "core/rng.h"
#include "gp/exact_gp.h"
#include "gp/rbf_kernel.h"
#include "tests/check.h"

#include <cmath>
#include <limits>
#include <vector>

namespace {

constexpr double kLog2Pi = 1.8378770664093454836;

// F(kern) = sum_ij W_ij k(a_i, b_j) by the direct kernel
double weighted_sum(const RbfKernel& kern, const std::vector<double>& W,
                    const std::vector<double>& A, int na, const std::vector<double>& B, int nb) {
    double s = 0.0;
    for (int i = 0; i < na; ++i)
        for (int j = 0; j < nb; ++j)
            s += W[i * nb + j] * kern.eval(A.data() + i * kern.dim, B.data() + j * kern.dim);
    return s;
}

void check_blocks(bool ard, Rng& rng) {
    const int dim = 5, na = 13, nb = 37;
    RbfKernel kern(dim, ard, std::log(1.7), std::log(1.1));
    if (ard)
        for (int d = 0; d < dim; ++d) kern.log_ell[d] = std::log(0.6 + 0.3 * d);
    std::vector<double> A(size_t(na) * dim), B(size_t(nb) * dim);
    for (double& v : A) v = 3.0 * rng.uniform_double() - 1.5;
    for (double& v : B) v = 3.0 * rng.uniform_double() - 1.5;
    std::vector<double> inv_ell(static_cast<size_t>(dim));
    kern.inverse_lengthscales(inv_ell.data());

    // the block, with a leading dimension wider than the block
    ScaledPoints a, b;
    a.reserve(na, dim);
    b.reserve(nb, dim);
    a.set(A.data(), na, nullptr, inv_ell.data());
    b.set(B.data(), nb, nullptr, inv_ell.data());
    const int ldk = nb + 3;
    std::vector<double> K(size_t(na) * ldk, -1.0);
    rbf_block(kern.sf2(), a, b, K.data(), ldk);
    for (int i = 0; i < na; ++i) {
        for (int j = 0; j < nb; ++j) {
            const double want = kern.eval(A.data() + i * dim, B.data() + j * dim);
            CHECK_NEAR(K[i * ldk + j], want, 1e-13 * want + 1e-300);
        }
        for (int j = nb; j < ldk; ++j) CHECK(K[i * ldk + j] == -1.0);
    }
    // a point against itself is sf2 up to the rounding of |a|^2 + |a|^2 - 2 a.a
    {
        std::vector<double> Kaa(size_t(na) * na);
        rbf_block(kern.sf2(), a, a, Kaa.data(), na);
        for (int i = 0; i < na; ++i) {
            CHECK_NEAR(Kaa[i * na + i], kern.sf2(), 1e-14);
            for (int j = 0; j < na; ++j) CHECK(Kaa[i * na + j] == Kaa[j * na + i]);
        }
    }

    // the same points transposed beforehand, with a padded leading dimension
    {
        const int ldx = nb + 5;
        std::vector<double> Bt(size_t(dim) * ldx, 0.0);
        for (int j = 0; j < nb; ++j)
            for (int d = 0; d < dim; ++d) Bt[d * ldx + j] = B[j * dim + d];
        ScaledPoints bc;
        bc.reserve(nb, dim, ldx);
        bc.set_cols(Bt.data(), ldx, nb, inv_ell.data());
        CHECK(bc.ld == ldx);
        for (int j = 0; j < nb; ++j) {
            CHECK(bc.sqnorm[j] == b.sqnorm[j]);
            for (int d = 0; d < dim; ++d) CHECK(bc.cols[d * ldx + j] == b.cols[d * nb + j]);
        }
        std::vector<double> K2(size_t(na) * ldk, -1.0);
        rbf_block(kern.sf2(), a, bc, K2.data(), ldk);
        for (size_t i = 0; i < K.size(); ++i) CHECK(K2[i] == K[i]);
    }

    // shift and scale: rows = (x - shift) * scale
    {
        std::vector<double> shift(static_cast<size_t>(dim)), scale(static_cast<size_t>(dim));
        for (int d = 0; d < dim; ++d) {
            shift[d] = 0.2 * d - 0.3;
            scale[d] = 0.5 + 0.1 * d;
        }
        ScaledPoints s;
        s.reserve(na, dim);
        s.set_rows(A.data(), na, shift.data(), scale.data());
        for (int i = 0; i < na; ++i) {
            double sq = 0.0;
            for (int d = 0; d < dim; ++d) {
                const double v = (A[i * dim + d] - shift[d]) * scale[d];
                CHECK(s.rows[i * dim + d] == v);
                sq += v * v;
            }
            CHECK_NEAR(s.sqnorm[i], sq, 1e-14 * sq);
        }
    }

    // gradient of F = sum W (.) K: H = W (.) K through rbf_block_grad, against direct sums of
    // the reference derivative and against central differences of F
    {
        std::vector<double> W(size_t(na) * nb), H(size_t(na) * nb);
        for (double& w : W) w = rng.normal_double();
        for (int i = 0; i < na; ++i)
            for (int j = 0; j < nb; ++j) H[i * nb + j] = W[i * nb + j] * K[i * ldk + j];
        const int np = kern.num_params();
        std::vector<double> grad(static_cast<size_t>(np), 0.5);
        std::vector<double> work(size_t(na) * dim + na + 2 * nb);
        rbf_block_grad(kern, H.data(), nb, a, b, grad.data(), work.data());
        for (int p = 0; p < np; ++p) {
            double direct = 0.0;
            for (int i = 0; i < na; ++i)
                for (int j = 0; j < nb; ++j)
                    direct += W[i * nb + j] *
                              kern.eval_grad(A.data() + i * dim, B.data() + j * dim, p);
            CHECK_NEAR(grad[p] - 0.5, direct, 1e-11 * std::fmax(1.0, std::fabs(direct)));
            RbfKernel kp = kern, km = kern;
            const double h = 1e-6;
            if (p == 0) {
                kp.log_sf2 += h;
                km.log_sf2 -= h;
            } else {
                kp.log_ell[p - 1] += h;
                km.log_ell[p - 1] -= h;
            }
            const double fd =
                (weighted_sum(kp, W, A, na, B, nb) - weighted_sum(km, W, A, na, B, nb)) / (2 * h);
            CHECK_NEAR(direct, fd, 1e-7 * std::fmax(1.0, std::fabs(fd)));
        }
    }
}

}  // namespace

int main() {
    Rng rng(3);

    // exp_minus: within 2 ulp of libm's exp over the whole range, exact at 0, the edges
    {
        double worst = 0.0;
        for (int i = 0; i < 200000; ++i) {
            const double h = i < 100000 ? 2.0 * rng.uniform_double() : 708.0 * rng.uniform_double();
            const double want = std::exp(-h);
            worst = std::fmax(worst, std::fabs(exp_minus(h) - want) / want);
        }
        CHECK(worst <= 2.3e-16);
        CHECK(exp_minus(0.0) == 1.0);
        CHECK(exp_minus(-0.0) == 1.0);
        CHECK_NEAR(exp_minus(708.0), std::exp(-708.0), 3e-16 * std::exp(-708.0));
        CHECK(exp_minus(708.5) == 0.0);
        CHECK(exp_minus(1e300) == 0.0);
        CHECK(exp_minus(std::numeric_limits<double>::infinity()) == 0.0);
        CHECK(std::isnan(exp_minus(std::numeric_limits<double>::quiet_NaN())));
        // ln 2 multiples land on powers of two
        CHECK_NEAR(exp_minus(10 * std::log(2.0)), 1.0 / 1024.0, 1e-18);
    }

    check_blocks(false, rng);
    check_blocks(true, rng);

    // the exact GP on one point: K = sf2 + sn2
    {
        RbfKernel kern(2, false, std::log(2.0), std::log(0.5));
        const double x[2] = {0.3, -0.2}, y[2] = {1.5, -0.5}, q[2] = {0.1, 0.4};
        const double sn2 = 0.1, Kxx = 2.0 + sn2;
        ExactGp gp;
        std::string err;
        CHECK(gp.fit(kern, std::log(sn2), x, y, 1, 2, &err));
        const double kq = 2.0 * std::exp(-0.5 * (0.04 + 0.36) / 0.25);
        double mean[2], var = 0.0;
        gp.predict(q, mean, &var);
        CHECK_NEAR(mean[0], kq * 1.5 / Kxx, 1e-14);
        CHECK_NEAR(mean[1], kq * -0.5 / Kxx, 1e-14);
        CHECK_NEAR(var, 2.0 - kq * kq / Kxx, 1e-14);
        const double lml = -0.5 * (1.5 * 1.5 + 0.5 * 0.5) / Kxx - std::log(Kxx) - kLog2Pi;
        CHECK_NEAR(gp.log_marginal_likelihood(), lml, 1e-13);
    }

    std::printf("gp kernel ok\n");
    return 0;
}
