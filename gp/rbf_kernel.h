// RBF (squared-exponential) kernel with log hyperparameters:
//
//   k(a, b) = sf2 * exp(-0.5 * sum_d (a_d - b_d)^2 / ell_d^2),   sf2 = exp(log_sf2)
//
// with ARD (one lengthscale ell_d = exp(log_ell[d]) per input dimension) or one shared ell
// (log_ell has one entry). Parameters are ordered: log sf2, then each log ell.
//
// The fast blocks work on ScaledPoints (inputs divided by their lengthscales, in the two layouts
// the products read) and use |a|^2 + |b|^2 - 2 a.b for the squared distance; RbfKernel::eval is
// the direct reference.
//
//   RbfKernel kern(30, /*ard=*/false);
//   ScaledPoints zs, xs;                 // reserve once, then set per evaluation
//   zs.reserve(64, 30); xs.reserve(2048, 30);
//   kern.inverse_lengthscales(inv_ell);
//   zs.set(Z, 64, nullptr, inv_ell); xs.set(X, 2048, nullptr, inv_ell);
//   rbf_block(kern.sf2(), zs, xs, Kzx, 2048);         // Kzx (64 x 2048)
#pragma once
#include <vector>

struct RbfKernel {
    int dim = 0;
    bool ard = false;
    double log_sf2 = 0.0;
    std::vector<double> log_ell;   // (dim) with ARD, (1) shared

    RbfKernel() = default;
    RbfKernel(int dim, bool ard, double log_sf2 = 0.0, double log_ell_all = 0.0);

    int num_lengthscales() const { return ard ? dim : 1; }
    int num_params() const { return 1 + num_lengthscales(); }
    double sf2() const;
    // inv_ell (dim) = 1 / ell_d for every input dimension
    void inverse_lengthscales(double* inv_ell) const;

    // k(a, b) for a, b (dim), by direct differences: the reference
    double eval(const double* a, const double* b) const;
    // d k(a, b) / d param, param 0 = log sf2, 1 + l = log ell_l: the reference
    double eval_grad(const double* a, const double* b, int param) const;
};

// Points with each coordinate shifted and scaled: rows[i][d] = (X[i][d] - shift[d]) * scale[d]
// (shift null means zero), e.g. scale = 1 / ell for standardised inputs.
struct ScaledPoints {
    int n = 0, dim = 0;
    int ld = 0;                   // leading dimension of cols (>= n)
    std::vector<double> rows;     // (n x dim)
    std::vector<double> cols;     // (dim x n, ld), the same values transposed
    std::vector<double> sqnorm;   // (n) sum_d value^2, one fma per term in increasing d

    // room for max_n points, and for cols with a leading dimension up to max_ld (>= max_n)
    void reserve(int max_n, int dim, int max_ld = 0);
    // rows, cols (ld = n) and sqnorm from X (n x dim); n <= the reserved max_n (no allocation)
    void set(const double* X, int n, const double* shift, const double* scale);
    // rows and sqnorm only (for points only ever used as the left operand of rbf_block)
    void set_rows(const double* X, int n, const double* shift, const double* scale);
    // cols (ld = ldx) and sqnorm only, from points already transposed: Xt (dim x n, ldx); for
    // points only ever used as the right operand of rbf_block and rbf_block_grad
    void set_cols(const double* Xt, int ldx, int n, const double* scale);
};

// K (a.n x b.n, ldk): K[i][j] = sf2 * exp(-0.5 * max(0, |a_i|^2 + |b_j|^2 - 2 a_i.b_j)); reads
// a.rows, a.sqnorm, b.cols and b.sqnorm
void rbf_block(double sf2, const ScaledPoints& a, const ScaledPoints& b, double* K, int ldk);

// Gradient of a scalar F through one kernel block. Given H = (dF/dK) (.) K elementwise
// (a.n x b.n, ldh), adds to grad (kern.num_params()):
//   d/d log sf2  = sum_ij H_ij
//   d/d log ell_l = sum_ij H_ij sum_{d in l} (a_id - b_jd)^2 / ell_d^2   (scaled coordinates)
// Reads a.rows and b.cols; work holds a.n * dim + a.n + 2 * b.n doubles.
void rbf_block_grad(const RbfKernel& kern, const double* H, int ldh, const ScaledPoints& a,
                    const ScaledPoints& b, double* grad, double* work);

// exp(-h) for h >= 0 in plain IEEE arithmetic (range reduction by ln 2, Taylor series to r^13,
// exponent from bits): within a few ulp of the exact value, the same bits on every machine, 0 for
// h > 708, NaN for NaN. The kernel blocks use it in their vectorised loops.
double exp_minus(double h);
