// k-means++ seeding and Lloyd refinement: how the sparse GP picks its inducing inputs.
//
// Seeding picks the first centre uniformly among the rows, then each next one with probability
// proportional to its squared distance to the nearest centre chosen so far (D^2 sampling), so
// the centres are distinct rows spread over the data. Lloyd iterations then move each centre to
// the mean of the rows nearest to it. All randomness comes from the Rng passed in.
//
//   KMeans km;
//   km.reserve(2048, 64, 30);
//   const int m = km.seed(X, n, 64, rng, Z, nullptr);   // Z (64 x 30)
//   km.refine(X, n, m, 3, Z);
#pragma once
#include <vector>

#include "core/rng.h"

class KMeans {
public:
    // sizes the workspace for up to max_n rows and max_k centres of dim coordinates
    void reserve(int max_n, int max_k, int dim);

    // Picks up to k centres among the rows of X (n x dim) into centres (k x dim); index (k, may
    // be null) receives the rows picked. Returns how many were picked: fewer than k only when X
    // has fewer than k distinct rows.
    int seed(const double* X, int n, int k, Rng& rng, double* centres, int* index);

    // iterations of Lloyd's algorithm on centres (k x dim); a centre left without rows stays put
    void refine(const double* X, int n, int k, int iterations, double* centres);

    // sum over the rows of X of the squared distance to the nearest of the k centres
    double quantisation_error(const double* X, int n, const double* centres, int k);

private:
    // loads X (n x dim) transposed into xt_
    void load(const double* X, int n);
    // nearest_[j] and assign_[j]: the nearest of the k centres to each loaded row
    void assign_all(int n, const double* centres, int k);

    int dim_ = 0;
    std::vector<double> xt_;        // (dim x n) the rows, transposed
    std::vector<double> nearest_;   // (n) squared distance to the nearest centre
    std::vector<double> dist_;      // (n) squared distance to one centre
    std::vector<int> assign_;       // (n) index of the nearest centre
    std::vector<double> sums_;      // (k x dim) coordinate sums per cluster
    std::vector<int> counts_;       // (k) rows per cluster
};
