// Dense double kernels of gp/dense.h against the plain reference loops: nn, tn and the upper
// forms bit for bit (same fma per term, same order; the zeros nn_upper skips add nothing), nt to
// rounding, over sizes that exercise every tile and panel edge, leading dimensions above the
// widths, and both accumulate modes; ddot and dsum against long-double sums, ddot_rows against
// ddot.
#include "core/rng.h"
#include "gp/dense.h"
#include "tests/check.h"

#include <cmath>
#include <cstring>
#include <vector>

namespace {

std::vector<double> random_matrix(int rows, int ld, Rng& rng) {
    std::vector<double> a(size_t(rows) * ld);
    for (double& v : a) v = 2.0 * rng.uniform_double() - 1.0;
    return a;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// nn, tn and nn_upper bit for bit, nt to rounding, for one shape and accumulate mode
void check_products(int m, int p, int k, bool accumulate, Rng& rng) {
    const int lda = k + 3, ldb = p + 5, ldc = p + 2;
    // nn: A (m x k), B (k x p)
    {
        const auto A = random_matrix(m, lda, rng), B = random_matrix(k, ldb, rng);
        auto C = random_matrix(m, ldc, rng), R = C;
        dgemm_nn(m, p, k, A.data(), lda, B.data(), ldb, C.data(), ldc, accumulate);
        dgemm_nn_ref(m, p, k, A.data(), lda, B.data(), ldb, R.data(), ldc, accumulate);
        CHECK(same_bits(C, R));   // including the untouched padding
    }
    // tn: A (k x m)
    {
        const int ldt = m + 4;
        const auto A = random_matrix(k, ldt, rng), B = random_matrix(k, ldb, rng);
        auto C = random_matrix(m, ldc, rng), R = C;
        dgemm_tn(m, p, k, A.data(), ldt, B.data(), ldb, C.data(), ldc, accumulate);
        dgemm_tn_ref(m, p, k, A.data(), ldt, B.data(), ldb, R.data(), ldc, accumulate);
        CHECK(same_bits(C, R));
    }
    // nn_upper: B (k x p) zero below its diagonal; the skipped terms add exact zeros in the
    // reference
    {
        const auto A = random_matrix(m, lda, rng);
        auto B = random_matrix(k, ldb, rng);
        for (int r = 0; r < k; ++r)
            for (int j = 0; j < p && j < r; ++j) B[r * ldb + j] = 0.0;
        auto C = random_matrix(m, ldc, rng), R = C;
        dgemm_nn_upper(m, p, k, A.data(), lda, B.data(), ldb, C.data(), ldc, accumulate);
        dgemm_nn_ref(m, p, k, A.data(), lda, B.data(), ldb, R.data(), ldc, accumulate);
        CHECK(same_bits(C, R));
    }
    // nt: B (p x k); the fast kernel sums in 8 interleaved parts
    {
        const int ldn = k + 1;
        const auto A = random_matrix(m, lda, rng), B = random_matrix(p, ldn, rng);
        auto C = random_matrix(m, ldc, rng), R = C;
        dgemm_nt(m, p, k, A.data(), lda, B.data(), ldn, C.data(), ldc, accumulate);
        dgemm_nt_ref(m, p, k, A.data(), lda, B.data(), ldn, R.data(), ldc, accumulate);
        for (int i = 0; i < m; ++i)
            for (int j = 0; j < ldc; ++j) {
                if (j < p) CHECK_NEAR(C[i * ldc + j], R[i * ldc + j], 1e-14 * k);
                else CHECK(C[i * ldc + j] == R[i * ldc + j]);
            }
    }
}

}  // namespace

int main() {
    Rng rng(5);
    for (int m : {1, 5, 8, 33, 70})
        for (int p : {1, 3, 4, 7, 8, 9, 31, 33, 64, 70, 130})
            for (int k : {1, 2, 9, 30, 64, 65, 150})
                for (bool accumulate : {false, true}) check_products(m, p, k, accumulate, rng);

    // tn_upper: the elements on and above C's diagonal bit for bit, nothing written past its
    // columns; also as a product split along k into accumulating calls
    for (int m : {1, 3, 4, 6, 17, 64, 65})
        for (int p : {1, 8, 40, 64, 72})
            for (int k : {1, 8, 13, 100}) {
                const int lda = m + 2, ldb = p + 1, ldc = p + 3;
                const auto A = random_matrix(k, lda, rng), B = random_matrix(k, ldb, rng);
                std::vector<double> C(size_t(m) * ldc, -7.0), R(size_t(m) * ldc, -7.0);
                dgemm_tn_upper(m, p, k, A.data(), lda, B.data(), ldb, C.data(), ldc, false);
                dgemm_tn_ref(m, p, k, A.data(), lda, B.data(), ldb, R.data(), ldc, false);
                const int k1 = k / 2;
                std::vector<double> S(size_t(m) * ldc, 0.0);
                dgemm_tn_upper(m, p, k1, A.data(), lda, B.data(), ldb, S.data(), ldc, true);
                dgemm_tn_upper(m, p, k - k1, A.data() + k1 * lda, lda, B.data() + k1 * ldb, ldb,
                               S.data(), ldc, true);
                for (int i = 0; i < m; ++i)
                    for (int j = 0; j < ldc; ++j) {
                        const double c = C[i * ldc + j], r = R[i * ldc + j];
                        if (j >= p) CHECK(c == -7.0);
                        else if (j >= i) CHECK(c == r && S[i * ldc + j] == r);
                        else CHECK(c == -7.0 || c == r);
                    }
            }

    // ddot and dsum against long-double sums; a fixed order means equal calls give equal bits
    for (int n : {0, 1, 7, 8, 9, 100, 1001}) {
        const auto a = random_matrix(1, n, rng), b = random_matrix(1, n, rng);
        long double dot = 0.0L, sum = 0.0L;
        for (int i = 0; i < n; ++i) {
            dot += (long double)a[i] * b[i];
            sum += a[i];
        }
        CHECK_NEAR(ddot(n, a.data(), b.data()), double(dot), 1e-15 * (n + 1));
        CHECK_NEAR(dsum(n, a.data()), double(sum), 1e-15 * (n + 1));
        CHECK(ddot(n, a.data(), b.data()) == ddot(n, a.data(), b.data()));
    }
    // ddot_rows is ddot per row, bit for bit
    for (int rows : {1, 3, 4, 9})
        for (int n : {0, 5, 8, 64, 67}) {
            const int lda = n + 2, ldb = n + 5;
            const auto A = random_matrix(rows, lda, rng), B = random_matrix(rows, ldb, rng);
            std::vector<double> out(static_cast<size_t>(rows));
            ddot_rows(rows, n, A.data(), lda, B.data(), ldb, out.data());
            for (int r = 0; r < rows; ++r)
                CHECK(out[r] == ddot(n, A.data() + r * lda, B.data() + r * ldb));
        }

    std::printf("gp dense ok\n");
    return 0;
}
