// k-means++: picks distinct rows, is reproducible from the seed, stops at the number of distinct
// rows, gives a lower quantisation error than uniformly random centres (averaged over seeds, on
// clustered data), and Lloyd iterations never increase the error.
#include "core/rng.h"
#include "gp/kmeans.h"
#include "tests/check.h"

#include <cmath>
#include <vector>

namespace {

// n points in dim dimensions around 12 well-separated cluster centres of unequal sizes
std::vector<double> clustered(int n, int dim, Rng& rng) {
    const int clusters = 12;
    std::vector<double> centre(size_t(clusters) * dim), X(size_t(n) * dim);
    for (double& c : centre) c = 20.0 * rng.uniform_double() - 10.0;
    for (int i = 0; i < n; ++i) {
        // cluster c gets weight proportional to c + 1
        const double u = rng.uniform_double() * clusters * (clusters + 1) / 2.0;
        int c = 0;
        double acc = 1.0;   // total weight of clusters 0..c
        while (acc <= u && c < clusters - 1) {
            ++c;
            acc += c + 1;
        }
        for (int d = 0; d < dim; ++d)
            X[i * dim + d] = centre[c * dim + d] + 0.3 * rng.normal_double();
    }
    return X;
}

}  // namespace

int main() {
    const int n = 600, dim = 4, k = 12;
    Rng data_rng(1);
    const std::vector<double> X = clustered(n, dim, data_rng);
    KMeans km;
    km.reserve(n, 32, dim);

    // distinct rows, reproducible
    {
        Rng r1(9), r2(9);
        std::vector<double> Z1(size_t(k) * dim), Z2(size_t(k) * dim);
        std::vector<int> i1(static_cast<size_t>(k)), i2(static_cast<size_t>(k));
        CHECK(km.seed(X.data(), n, k, r1, Z1.data(), i1.data()) == k);
        CHECK(km.seed(X.data(), n, k, r2, Z2.data(), i2.data()) == k);
        for (int c = 0; c < k; ++c) {
            CHECK(i1[c] == i2[c]);
            CHECK(i1[c] >= 0 && i1[c] < n);
            for (int d = 0; d < dim; ++d) CHECK(Z1[c * dim + d] == X[i1[c] * dim + d]);
            for (int e = 0; e < c; ++e) CHECK(i1[e] != i1[c]);
        }
    }

    // fewer distinct rows than centres: 5 distinct rows repeated
    {
        std::vector<double> R(size_t(50) * dim);
        for (int i = 0; i < 50; ++i)
            for (int d = 0; d < dim; ++d) R[i * dim + d] = double((i % 5) * (d + 1));
        Rng r(4);
        std::vector<double> Z(size_t(8) * dim);
        std::vector<int> idx(8);
        CHECK(km.seed(R.data(), 50, 8, r, Z.data(), idx.data()) == 5);
        for (int c = 0; c < 5; ++c)
            for (int e = 0; e < c; ++e) CHECK(idx[e] % 5 != idx[c] % 5);
    }

    // lower quantisation error than random distinct rows, on average over 20 seeds, and Lloyd
    // never makes it worse
    {
        double err_pp = 0.0, err_random = 0.0;
        for (int s = 0; s < 20; ++s) {
            Rng r(100 + s);
            std::vector<double> Z(size_t(k) * dim);
            CHECK(km.seed(X.data(), n, k, r, Z.data(), nullptr) == k);
            const double e0 = km.quantisation_error(X.data(), n, Z.data(), k);
            err_pp += e0;
            double prev = e0;
            for (int it = 0; it < 4; ++it) {
                km.refine(X.data(), n, k, 1, Z.data());
                const double e = km.quantisation_error(X.data(), n, Z.data(), k);
                CHECK(e <= prev * (1.0 + 1e-12));
                prev = e;
            }
            // random: k distinct rows by a partial Fisher-Yates shuffle
            std::vector<int> perm(static_cast<size_t>(n));
            for (int i = 0; i < n; ++i) perm[i] = i;
            for (int c = 0; c < k; ++c) {
                const int j = c + int(r.below(uint64_t(n - c)));
                std::swap(perm[c], perm[j]);
                for (int d = 0; d < dim; ++d) Z[c * dim + d] = X[perm[c] * dim + d];
            }
            err_random += km.quantisation_error(X.data(), n, Z.data(), k);
        }
        CHECK(err_pp < 0.5 * err_random);
    }

    // quantisation error by hand: two rows, one centre at the first
    {
        const double P[4] = {0, 0, 3, 4}, C[2] = {0, 0};
        KMeans small;
        small.reserve(2, 1, 2);
        CHECK(small.quantisation_error(P, 2, C, 1) == 25.0);
    }

    std::printf("gp kmeans ok\n");
    return 0;
}
