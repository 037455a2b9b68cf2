// Per-dimension input standardisation, fitted on a data set and applied the same way to queries:
// z_d = (x_d - mean_d) / std_d. A dimension whose standard deviation is below min_std (a constant
// input, e.g. a fixed goal) keeps std 1, so it only shifts.
//
//   Standardizer s;
//   s.fit(X, n, dim);          // X (n x dim)
//   s.apply(Xq, b, Zq);        // Zq (b x dim)
#pragma once
#include <vector>

struct Standardizer {
    std::vector<double> mean;   // (dim)
    std::vector<double> std;    // (dim)

    int dim() const { return int(mean.size()); }
    // mean 0, std 1
    void set_identity(int dim);
    // population mean and standard deviation of each column of X (n x dim), n >= 1; sizes the
    // vectors to dim (no allocation when they already have that size)
    void fit(const double* X, int n, int dim, double min_std = 1e-8);
    // Z (n x dim) = (X - mean) / std; Z may be X
    void apply(const double* X, int n, double* Z) const;
};
