// Cholesky: factor against the reconstruction L L^T = A, solves against their residuals,
// log-determinant against Gaussian elimination written here, jitter escalation on singular and
// nearly singular matrices, and a clear failure on an indefinite matrix.
#include "core/chol.h"
#include "core/rng.h"
#include "tests/check.h"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace {

// A (n x n, lda) = G G^T / n + 0.5 I with G standard normal: symmetric positive definite.
// The strict upper triangle and the padding are NaN: the factor must never read them.
std::vector<double> random_spd(int n, int lda, Rng& rng) {
    std::vector<double> G(size_t(n) * n), A(size_t(n) * lda, std::nan(""));
    for (double& g : G) g = rng.normal_double();
    for (int i = 0; i < n; ++i)
        for (int j = 0; j <= i; ++j) {
            double s = 0.0;
            for (int k = 0; k < n; ++k) s += G[i * n + k] * G[j * n + k];
            A[i * lda + j] = s / n + (i == j ? 0.5 : 0.0);
        }
    return A;
}

// symmetric element of a lower-stored matrix
double sym(const std::vector<double>& A, int lda, int i, int j) {
    return i >= j ? A[i * lda + j] : A[j * lda + i];
}

double max_abs_lower(const std::vector<double>& A, int n, int lda) {
    double m = 0.0;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j <= i; ++j) m = std::fmax(m, std::fabs(A[i * lda + j]));
    return m;
}

// log |det A| by Gaussian elimination with partial pivoting on a dense copy
double logdet_lu(const std::vector<double>& A, int n, int lda) {
    std::vector<double> U(size_t(n) * n);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) U[i * n + j] = sym(A, lda, i, j);
    double logdet = 0.0;
    for (int c = 0; c < n; ++c) {
        int p = c;
        for (int r = c + 1; r < n; ++r)
            if (std::fabs(U[r * n + c]) > std::fabs(U[p * n + c])) p = r;
        if (p != c)
            for (int j = 0; j < n; ++j) std::swap(U[c * n + j], U[p * n + j]);
        logdet += std::log(std::fabs(U[c * n + c]));
        for (int r = c + 1; r < n; ++r) {
            const double f = U[r * n + c] / U[c * n + c];
            for (int j = c; j < n; ++j) U[r * n + j] -= f * U[c * n + j];
        }
    }
    return logdet;
}

// element (i, j) of L L^T from the lower factor stored in L (ldl)
double llt(const std::vector<double>& L, int ldl, int i, int j) {
    double s = 0.0;
    for (int k = 0; k <= std::min(i, j); ++k) s += L[i * ldl + k] * L[j * ldl + k];
    return s;
}

void check_factor_and_solves(int n, Rng& rng) {
    const int lda = n + 3;
    const std::vector<double> A = random_spd(n, lda, rng);
    std::vector<double> L = A;
    double pivot = 0.0;
    CHECK(chol_factor(L.data(), n, lda, &pivot) == -1);
    const double scale = max_abs_lower(A, n, lda);

    // reconstruction from the lower triangle; L^T in the strict upper triangle
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            if (j <= i) CHECK_NEAR(llt(L, lda, i, j), A[i * lda + j], 1e-13 * n * scale);
            else CHECK(L[i * lda + j] == L[j * lda + i]);
        }
    // padding columns beyond n are untouched
    for (int i = 0; i < n; ++i)
        for (int j = n; j < lda; ++j) CHECK(std::isnan(L[i * lda + j]));

    // vector solves: residuals of L y = b, L^T z = b and A x = b
    std::vector<double> b(n), y(n), z(n), x(n);
    for (double& v : b) v = rng.normal_double();
    y = b;
    tri_solve_l(L.data(), n, lda, y.data());
    z = b;
    tri_solve_lt(L.data(), n, lda, z.data());
    x = b;
    chol_solve(L.data(), n, lda, x.data());
    double xnorm = 0.0;
    for (double v : x) xnorm = std::fmax(xnorm, std::fabs(v));
    for (int i = 0; i < n; ++i) {
        double ly = 0.0, ltz = 0.0, ax = 0.0;
        for (int k = 0; k <= i; ++k) ly += L[i * lda + k] * y[k];
        for (int k = i; k < n; ++k) ltz += L[k * lda + i] * z[k];
        for (int k = 0; k < n; ++k) ax += sym(A, lda, i, k) * x[k];
        CHECK_NEAR(ly, b[i], 1e-12 * n);
        CHECK_NEAR(ltz, b[i], 1e-12 * n);
        CHECK_NEAR(ax, b[i], 1e-12 * n * scale * std::fmax(1.0, xnorm));
    }

    // matrix solves for column counts that exercise every panel width (32, 8, 1)
    for (int m : {1, 5, 8, 37, 70}) {
        const int ldb = m + 2;
        std::vector<double> B(size_t(n) * ldb), X, Y;
        for (double& v : B) v = rng.normal_double();
        X = B;
        tri_solve_l_mat(L.data(), n, lda, X.data(), m, ldb);
        Y = B;
        tri_solve_lt_mat(L.data(), n, lda, Y.data(), m, ldb);
        for (int c = 0; c < m; ++c) {
            // the same column solved as a vector
            std::vector<double> col(n), colt(n);
            for (int i = 0; i < n; ++i) col[i] = colt[i] = B[i * ldb + c];
            tri_solve_l(L.data(), n, lda, col.data());
            tri_solve_lt(L.data(), n, lda, colt.data());
            for (int i = 0; i < n; ++i) {
                double lx = 0.0, lty = 0.0;
                for (int k = 0; k <= i; ++k) lx += L[i * lda + k] * X[k * ldb + c];
                for (int k = i; k < n; ++k) lty += L[k * lda + i] * Y[k * ldb + c];
                CHECK_NEAR(lx, B[i * ldb + c], 1e-12 * n);
                CHECK_NEAR(lty, B[i * ldb + c], 1e-12 * n);
                CHECK_NEAR(X[i * ldb + c], col[i], 1e-12 * n * std::fmax(1.0, std::fabs(col[i])));
                CHECK_NEAR(Y[i * ldb + c], colt[i], 1e-12 * n * std::fmax(1.0, std::fabs(colt[i])));
            }
        }
        // out of place with a scale: the same bits as scaling a copy and solving it in place
        {
            std::vector<double> S = B, O(B.size(), -3.0);
            for (int i = 0; i < n; ++i)
                for (int c = 0; c < m; ++c) S[i * ldb + c] *= 0.75;
            tri_solve_l_mat(L.data(), n, lda, S.data(), m, ldb);
            const int ldo = m + 1;
            O.assign(size_t(n) * ldo, -3.0);
            tri_solve_l_mat_from(L.data(), n, lda, 0.75, B.data(), ldb, O.data(), m, ldo);
            for (int i = 0; i < n; ++i)
                for (int c = 0; c < ldo; ++c)
                    CHECK(O[i * ldo + c] == (c < m ? S[i * ldb + c] : -3.0));
        }
        // padding columns beyond m are untouched
        for (int i = 0; i < n; ++i)
            for (int c = m; c < ldb; ++c) {
                CHECK(X[i * ldb + c] == B[i * ldb + c]);
                CHECK(Y[i * ldb + c] == B[i * ldb + c]);
            }
    }

    // log-determinant against the product of the LU pivots
    const double want = logdet_lu(A, n, lda);
    CHECK_NEAR(chol_logdet(L.data(), n, lda), want, 1e-11 * std::fmax(1.0, std::fabs(want)) * n);
}

}  // namespace

int main() {
    Rng rng(2024);
    for (int n : {1, 2, 7, 33, 100}) check_factor_and_solves(n, rng);

    // a 1 x 1 and a 2 x 2 case by hand: [[4, 2], [2, 10]] = L L^T with L = [[2, 0], [1, 3]]
    {
        double a[4] = {4, -1, 2, 10};
        CHECK(chol_factor(a, 2, 2) == -1);
        CHECK(a[0] == 2.0 && a[2] == 1.0 && a[3] == 3.0 && a[1] == 1.0);
        CHECK_NEAR(chol_logdet(a, 2, 2), std::log(36.0), 1e-15);
        double x[2] = {8, 22};   // A [1, 2]^T
        chol_solve(a, 2, 2, x);
        CHECK_NEAR(x[0], 1.0, 1e-14);
        CHECK_NEAR(x[1], 2.0, 1e-14);
    }

    // singular PSD: all ones has an exactly zero second pivot
    {
        const int n = 5;
        std::vector<double> A(n * n, 1.0), L(n * n, 0.0);
        std::vector<double> work = A;
        double pivot = -1.0;
        CHECK(chol_factor(work.data(), n, n, &pivot) == 1);
        CHECK(pivot == 0.0);
        CholJitterInfo info;
        std::string err;
        CHECK(chol_factor_jitter(A.data(), n, n, L.data(), n, 1e-10, 1e-2, &info, &err));
        CHECK(info.attempts == 1 && info.failed_pivot == -1);
        CHECK_NEAR(info.jitter, 1e-10, 1e-25);
        for (double v : A) CHECK(v == 1.0);   // input untouched
        for (int i = 0; i < n; ++i)
            for (int j = 0; j <= i; ++j)
                CHECK_NEAR(llt(L, n, i, j), 1.0 + (i == j ? info.jitter : 0.0), 1e-12);
    }

    // singular PSD of rank 4 in 10 dimensions: G G^T succeeds with some jitter
    {
        const int n = 10, r = 4;
        std::vector<double> G(n * r), A(n * n), L(n * n);
        for (double& g : G) g = rng.normal_double();
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) {
                double s = 0.0;
                for (int k = 0; k < r; ++k) s += G[i * r + k] * G[j * r + k];
                A[i * n + j] = s;
            }
        CholJitterInfo info;
        std::string err;
        CHECK(chol_factor_jitter(A.data(), n, n, L.data(), n, 1e-12, 1e-2, &info, &err));
        CHECK(info.jitter >= 1e-12 && info.jitter <= 1e-2);
        for (int i = 0; i < n; ++i)
            for (int j = 0; j <= i; ++j)
                CHECK_NEAR(llt(L, n, i, j), A[i * n + j] + (i == j ? info.jitter : 0.0), 1e-9);
    }

    // escalation count: ones - 1e-6 I has eigenvalues n - 1e-6 and -1e-6, so jitter 1e-9,
    // 1e-8, 1e-7 fail, 1e-6 leaves an exact or rounding-level zero eigenvalue, 1e-5 succeeds
    {
        const int n = 4;
        std::vector<double> A(n * n, 1.0), L(n * n);
        for (int i = 0; i < n; ++i) A[i * n + i] -= 1e-6;
        CholJitterInfo info;
        std::string err;
        CHECK(chol_factor_jitter(A.data(), n, n, L.data(), n, 1e-9, 1.0, &info, &err));
        CHECK(info.attempts == 4 || info.attempts == 5);
        CHECK(info.jitter > 0.9e-6 && info.jitter < 1.1e-5);
        CHECK(info.failed_pivot == -1);
    }

    // indefinite: fails with the pivot, its value and the last jitter in the message
    {
        const int n = 4;
        std::vector<double> A = {1, 0, 0, 0,  0.1, 2, 0, 0,  0, 0.2, -3, 0,  0, 0, 0.1, 4};
        std::vector<double> L(n * n);
        CholJitterInfo info;
        std::string err;
        CHECK(!chol_factor_jitter(A.data(), n, n, L.data(), n, 1e-8, 1e-2, &info, &err));
        CHECK(info.attempts == 7);
        CHECK(info.failed_pivot == 2);
        CHECK_NEAR(info.jitter, 1e-2, 1e-12);
        // pivot 2 = (-3 + j) - 0.2^2 / (2 + j - 0.1^2 / (1 + j))
        const double j = info.jitter;
        const double l11 = (2 + j) - 0.01 / (1 + j);
        CHECK_NEAR(info.pivot_value, (-3 + j) - 0.04 / l11, 1e-12);
        CHECK(err.find("pivot 2 of 4") != std::string::npos);
        CHECK(err.find("jitter 0.01") != std::string::npos);
        // a bad jitter range is an error, not a loop
        CHECK(!chol_factor_jitter(A.data(), n, n, L.data(), n, 0.0, 1e-2, &info, &err));
        CHECK(err.find("jitter range") != std::string::npos);
    }

    // a NaN entry fails the factor instead of producing NaN silently
    {
        double a[4] = {1, 0, std::numeric_limits<double>::quiet_NaN(), 1};
        CHECK(chol_factor(a, 2, 2) == 1);
    }

    std::printf("chol ok\n");
    return 0;
}
