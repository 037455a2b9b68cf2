// k-means++ and Lloyd iterations with distances computed as exact differences.
#include "gp/kmeans.h"

#include <cstddef>

#include "core/vector_clones.h"

namespace {

// out[j] = sum_d (xt[d][j] - c[d])^2 for the n loaded rows, xt (dim x n)
VECTOR_CLONES
void squared_distances(const double* xt, int n, int dim, const double* c, double* out) {
    for (int j = 0; j < n; ++j) out[j] = 0.0;
    for (int d = 0; d < dim; ++d) {
        const double* x = xt + d * n;
        const double cd = c[d];
        for (int j = 0; j < n; ++j) {
            const double u = x[j] - cd;
            out[j] += u * u;
        }
    }
}

}  // namespace

void KMeans::reserve(int max_n, int max_k, int dim) {
    dim_ = dim;
    xt_.resize(size_t(max_n) * dim);
    nearest_.resize(size_t(max_n));
    dist_.resize(size_t(max_n));
    assign_.resize(size_t(max_n));
    sums_.resize(size_t(max_k) * dim);
    counts_.resize(size_t(max_k));
}

void KMeans::load(const double* X, int n) {
    for (int j = 0; j < n; ++j)
        for (int d = 0; d < dim_; ++d) xt_[d * n + j] = X[j * dim_ + d];
}

void KMeans::assign_all(int n, const double* centres, int k) {
    for (int c = 0; c < k; ++c) {
        double* target = c == 0 ? nearest_.data() : dist_.data();
        squared_distances(xt_.data(), n, dim_, centres + c * dim_, target);
        if (c == 0) {
            for (int j = 0; j < n; ++j) assign_[j] = 0;
            continue;
        }
        // strictly nearer wins, so ties keep the lower index
        for (int j = 0; j < n; ++j)
            if (dist_[j] < nearest_[j]) {
                nearest_[j] = dist_[j];
                assign_[j] = c;
            }
    }
}

int KMeans::seed(const double* X, int n, int k, Rng& rng, double* centres, int* index) {
    if (n <= 0 || k <= 0) return 0;
    load(X, n);
    // the first centre uniformly
    int pick = int(rng.below(uint64_t(n)));
    int chosen = 0;
    for (;;) {
        for (int d = 0; d < dim_; ++d) centres[chosen * dim_ + d] = X[pick * dim_ + d];
        if (index) index[chosen] = pick;
        // squared distance of every row to its nearest centre
        double* target = chosen == 0 ? nearest_.data() : dist_.data();
        squared_distances(xt_.data(), n, dim_, centres + chosen * dim_, target);
        if (chosen > 0)
            for (int j = 0; j < n; ++j)
                if (dist_[j] < nearest_[j]) nearest_[j] = dist_[j];
        ++chosen;
        if (chosen == k) break;
        // the next centre with probability proportional to that distance
        double total = 0.0;
        for (int j = 0; j < n; ++j) total += nearest_[j];
        if (!(total > 0.0)) break;   // every row coincides with a centre
        const double u = rng.uniform_double() * total;
        double running = 0.0;
        pick = -1;
        for (int j = 0; j < n; ++j) {
            if (!(nearest_[j] > 0.0)) continue;
            running += nearest_[j];
            pick = j;   // the last positive row if rounding leaves running <= u
            if (running > u) break;
        }
    }
    return chosen;
}

void KMeans::refine(const double* X, int n, int k, int iterations, double* centres) {
    if (n <= 0 || k <= 0) return;
    load(X, n);
    for (int it = 0; it < iterations; ++it) {
        assign_all(n, centres, k);
        // each centre to the mean of its rows
        for (int i = 0; i < k * dim_; ++i) sums_[i] = 0.0;
        for (int c = 0; c < k; ++c) counts_[c] = 0;
        for (int j = 0; j < n; ++j) {
            const int c = assign_[j];
            counts_[c]++;
            for (int d = 0; d < dim_; ++d) sums_[c * dim_ + d] += X[j * dim_ + d];
        }
        for (int c = 0; c < k; ++c) {
            if (counts_[c] == 0) continue;
            for (int d = 0; d < dim_; ++d) centres[c * dim_ + d] = sums_[c * dim_ + d] / counts_[c];
        }
    }
}

double KMeans::quantisation_error(const double* X, int n, const double* centres, int k) {
    if (n <= 0 || k <= 0) return 0.0;
    load(X, n);
    assign_all(n, centres, k);
    double total = 0.0;
    for (int j = 0; j < n; ++j) total += nearest_[j];
    return total;
}
