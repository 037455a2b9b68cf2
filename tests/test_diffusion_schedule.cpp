// VpSchedule: the N = 5 constants against the golden values of spec algorithm.md §2, and for
// other N the defining formulas (recomputed here in double) and the identities that tie the
// constants together: abar = prod alpha, c1 + c2 sqrt(abar) = sqrt(abar_prev) (a noise-free
// x_t = sqrt(abar) x0 maps to the noise-free x_{t-1}), c2^2 (1 - abar) + posterior variance =
// 1 - abar_prev (the reverse step keeps the forward marginal's variance).
#include <cmath>
#include <vector>

#include "diffusion/vp_schedule.h"
#include "tests/check.h"

namespace {

// every constant against the formulas, recomputed independently in double; tol covers the
// float rounding of values of magnitude <= 1 (sqrt(1/abar) is checked relative to its size)
void check_formulas(const VpSchedule& s) {
    const int N = s.steps;
    double abar = 1.0;
    for (int i = 0; i < N; ++i) {
        const double t = i + 1;
        const double alpha = std::exp(-0.1 / N - 4.95 * (2 * t - 1) / (double(N) * N));
        const double prev = abar;
        abar *= alpha;
        const double tol = 1e-7;
        CHECK_NEAR(s.alpha[i], alpha, tol);
        CHECK_NEAR(s.beta[i], 1.0 - alpha, tol);
        CHECK_NEAR(s.alpha_bar[i], abar, tol);
        CHECK_NEAR(s.alpha_bar_prev[i], prev, tol);
        CHECK_NEAR(s.sqrt_alpha_bar[i], std::sqrt(abar), tol);
        CHECK_NEAR(s.sqrt_one_minus_alpha_bar[i], std::sqrt(1.0 - abar), tol);
        CHECK_NEAR(s.sqrt_recip_alpha_bar[i], 1.0 / std::sqrt(abar), 1e-7 / std::sqrt(abar));
        CHECK_NEAR(s.sqrt_recipm1_alpha_bar[i], std::sqrt(1.0 / abar - 1.0),
                   1e-7 / std::sqrt(abar));
    }
}

// the identities between the stored constants, in double from the stored floats
void check_identities(const VpSchedule& s) {
    const double tol = 1e-6;
    double prod = 1.0;
    for (int i = 0; i < s.steps; ++i) {
        const double alpha = s.alpha[i], abar = s.alpha_bar[i], prev = s.alpha_bar_prev[i];
        const double c1 = s.posterior_c1[i], c2 = s.posterior_c2[i];
        const double var = s.posterior_variance[i];
        prod *= alpha;
        CHECK_NEAR(abar, prod, tol);
        CHECK_NEAR(prev, i == 0 ? 1.0 : double(s.alpha_bar[i - 1]), 0.0);
        CHECK_NEAR(alpha + s.beta[i], 1.0, tol);
        CHECK_NEAR(c1 + c2 * std::sqrt(abar), std::sqrt(prev), tol);
        CHECK_NEAR(c2 * c2 * (1.0 - abar) + var, 1.0 - prev, tol);
        CHECK_NEAR(double(s.posterior_std[i]) * s.posterior_std[i], var, tol);
        CHECK_NEAR(double(s.sqrt_alpha_bar[i]) * s.sqrt_alpha_bar[i] +
                       double(s.sqrt_one_minus_alpha_bar[i]) * s.sqrt_one_minus_alpha_bar[i],
                   1.0, tol);
        // sqrt(1/abar)^2 - sqrt(1/abar - 1)^2 = 1, relative to the size of the squares
        const double r = s.sqrt_recip_alpha_bar[i], rm1 = s.sqrt_recipm1_alpha_bar[i];
        CHECK_NEAR(r * r - rm1 * rm1, 1.0, tol * r * r);
        // noise is added in decreasing amounts towards the data
        if (i > 0) CHECK(s.alpha_bar[i] < s.alpha_bar[i - 1] && s.posterior_variance[i] > 0);
    }
    // the first step's posterior is a point mass at x0
    CHECK(s.posterior_variance[0] == 0.0f && s.posterior_std[0] == 0.0f);
    CHECK_NEAR(s.posterior_c1[0], 1.0, tol);
    CHECK_NEAR(s.posterior_c2[0], 0.0, tol);
}

void check_golden(const std::vector<float>& got, const std::vector<double>& want) {
    CHECK(got.size() == want.size());
    for (size_t i = 0; i < want.size(); ++i) CHECK_NEAR(got[i], want[i], 1e-5);
}

}  // namespace

int main() {
    const VpSchedule s(5);
    CHECK(s.steps == 5);
    check_golden(s.beta, {0.195875, 0.458818, 0.635781, 0.754878, 0.835031});
    check_golden(s.alpha_bar, {0.804125, 0.435178, 0.158500, 0.038852, 0.006409});
    check_golden(s.posterior_variance, {0, 0.159114, 0.426742, 0.660907, 0.807766});
    check_golden(s.posterior_c1, {1, 0.728435, 0.498410, 0.312681, 0.165654});
    check_golden(s.posterior_c2, {0, 0.255116, 0.405078, 0.433466, 0.392901});
    check_formulas(s);
    check_identities(s);

    for (int N : {1, 2, 3, 10, 50, 100}) {
        const VpSchedule other(N);
        CHECK(other.steps == N && int(other.posterior_c2.size()) == N);
        check_formulas(other);
        check_identities(other);
        // whatever N, the chain ends at the same total noise: abar_N = exp(-0.1 - 4.95)
        CHECK_NEAR(other.alpha_bar[N - 1], std::exp(-5.05), 1e-6);
    }
    return 0;
}
