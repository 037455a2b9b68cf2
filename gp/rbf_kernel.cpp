// RBF kernel: reference evaluation, scaled points, fast blocks and their gradient.
#include "gp/rbf_kernel.h"

#include <cmath>
#include <cstdint>
#include <cstring>

#include "gp/dense.h"
#include "core/vector_clones.h"

namespace {

INLINE_KERNEL int64_t to_bits(double x) {
    int64_t b;
    std::memcpy(&b, &x, sizeof b);
    return b;
}

INLINE_KERNEL double from_bits(int64_t b) {
    double x;
    std::memcpy(&x, &b, sizeof x);
    return x;
}

// exp(-h) for h >= 0 without branches: the clamps are integer selects on the bit patterns
// (which order like the values for h >= 0), because floating-point comparisons would keep the
// loop from vectorising
INLINE_KERNEL double exp_minus_kernel(double h) {
    const int64_t hb = to_bits(h) & INT64_MAX;   // |h|
    const int64_t cap = to_bits(708.0);
    const double x = -from_bits(hb < cap ? hb : cap);
    // x = k ln2 + r with k = round(x / ln2): adding 1.5 * 2^52 rounds to an integer held in the
    // low mantissa bits; r = x - k ln2 with ln2 split in two, each step a single rounding
    const double shifter = 0x1.8p52;
    const double t = std::fma(x, 1.4426950408889634074, shifter);
    const double kd = t - shifter;
    const double r_hi = std::fma(-kd, 6.93147180369123816490e-01, x);
    const double r = std::fma(-kd, 1.90821492927058770002e-10, r_hi);
    // exp(r) for |r| <= ln2 / 2: Taylor series to r^13 (truncation below 5e-18), Horner by fma
    double p = 1.0 / 6227020800.0;
    p = std::fma(p, r, 1.0 / 479001600.0);
    p = std::fma(p, r, 1.0 / 39916800.0);
    p = std::fma(p, r, 1.0 / 3628800.0);
    p = std::fma(p, r, 1.0 / 362880.0);
    p = std::fma(p, r, 1.0 / 40320.0);
    p = std::fma(p, r, 1.0 / 5040.0);
    p = std::fma(p, r, 1.0 / 720.0);
    p = std::fma(p, r, 1.0 / 120.0);
    p = std::fma(p, r, 1.0 / 24.0);
    p = std::fma(p, r, 1.0 / 6.0);
    p = std::fma(p, r, 0.5);
    p = std::fma(p, r, 1.0);
    p = std::fma(p, r, 1.0);
    // times 2^k from the exponent field: k = bits(t) - bits(shifter), -1022 <= k <= 0
    const int64_t k = to_bits(t) - to_bits(shifter);
    const int64_t y = to_bits(p * from_bits((k + 1023) << 52));
    // h > 708 underflows to 0; NaN stays NaN
    const int64_t y_range = hb > cap ? 0 : y;
    return from_bits(hb > to_bits(HUGE_VAL) ? to_bits(NAN) : y_range);
}

// K[i][j] = sf2 * exp(-0.5 * max(0, asq[i] + bsq[j] - 2 K[i][j])) over K (na x nb, ldk) that
// holds the dot products
VECTOR_CLONES
void dots_to_rbf(int na, int nb, double sf2, const double* asq, const double* bsq, double* K,
                 int ldk) {
    for (int i = 0; i < na; ++i) {
        double* row = K + i * ldk;
        const double ai = asq[i];
        for (int j = 0; j < nb; ++j) {
            const double d2 = (ai + bsq[j]) - 2.0 * row[j];
            // 0.5 (d2 + |d2|) is max(d2, 0) exactly, and keeps a NaN
            row[j] = sf2 * exp_minus_kernel(0.25 * (d2 + std::fabs(d2)));
        }
    }
}

}  // namespace

double exp_minus(double h) { return exp_minus_kernel(h); }

RbfKernel::RbfKernel(int dim_, bool ard_, double log_sf2_, double log_ell_all)
    : dim(dim_), ard(ard_), log_sf2(log_sf2_), log_ell(size_t(ard_ ? dim_ : 1), log_ell_all) {}

double RbfKernel::sf2() const { return std::exp(log_sf2); }

void RbfKernel::inverse_lengthscales(double* inv_ell) const {
    for (int d = 0; d < dim; ++d) inv_ell[d] = 1.0 / std::exp(log_ell[ard ? d : 0]);
}

double RbfKernel::eval(const double* a, const double* b) const {
    double s = 0.0;
    for (int d = 0; d < dim; ++d) {
        const double u = (a[d] - b[d]) / std::exp(log_ell[ard ? d : 0]);
        s += u * u;
    }
    return sf2() * std::exp(-0.5 * s);
}

double RbfKernel::eval_grad(const double* a, const double* b, int param) const {
    const double k = eval(a, b);
    if (param == 0) return k;
    double s = 0.0;
    for (int d = 0; d < dim; ++d) {
        if (ard && d != param - 1) continue;
        const double u = (a[d] - b[d]) / std::exp(log_ell[ard ? d : 0]);
        s += u * u;
    }
    return k * s;
}

void ScaledPoints::reserve(int max_n, int dim_, int max_ld) {
    dim = dim_;
    rows.resize(size_t(max_n) * dim_);
    cols.resize(size_t(max_ld > max_n ? max_ld : max_n) * dim_);
    sqnorm.resize(size_t(max_n));
}

VECTOR_CLONES
void ScaledPoints::set_rows(const double* X, int n_, const double* shift, const double* scale) {
    n = n_;
    for (int i = 0; i < n; ++i) {
        const double* x = X + i * dim;
        double* r = rows.data() + i * dim;
        if (shift)
            for (int d = 0; d < dim; ++d) r[d] = (x[d] - shift[d]) * scale[d];
        else
            for (int d = 0; d < dim; ++d) r[d] = x[d] * scale[d];
        double s = 0.0;
        for (int d = 0; d < dim; ++d) s = std::fma(r[d], r[d], s);
        sqnorm[i] = s;
    }
}

void ScaledPoints::set(const double* X, int n_, const double* shift, const double* scale) {
    set_rows(X, n_, shift, scale);
    ld = n;
    // transposed in blocks of 8 points, so each write fills part of one cache line
    for (int i0 = 0; i0 < n; i0 += 8) {
        const int i1 = i0 + 8 < n ? i0 + 8 : n;
        for (int d = 0; d < dim; ++d)
            for (int i = i0; i < i1; ++i) cols[d * ld + i] = rows[i * dim + d];
    }
}

VECTOR_CLONES
void ScaledPoints::set_cols(const double* Xt, int ldx, int n_, const double* scale) {
    n = n_;
    ld = ldx;
    for (int j = 0; j < n; ++j) sqnorm[j] = 0.0;
    for (int d = 0; d < dim; ++d) {
        const double* x = Xt + d * ldx;
        double* c = cols.data() + d * ld;
        const double sd = scale[d];
        for (int j = 0; j < n; ++j) {
            c[j] = x[j] * sd;
            sqnorm[j] = std::fma(c[j], c[j], sqnorm[j]);
        }
    }
}

void rbf_block(double sf2, const ScaledPoints& a, const ScaledPoints& b, double* K, int ldk) {
    dgemm_nn(a.n, b.n, a.dim, a.rows.data(), a.dim, b.cols.data(), b.ld, K, ldk, false);
    dots_to_rbf(a.n, b.n, sf2, a.sqnorm.data(), b.sqnorm.data(), K, ldk);
}

void rbf_block_grad(const RbfKernel& kern, const double* H, int ldh, const ScaledPoints& a,
                    const ScaledPoints& b, double* grad, double* work) {
    const int dim = a.dim, na = a.n, nb = b.n;
    double* HB = work;               // (na x dim) H times b's scaled rows
    double* row_sum = HB + na * dim;  // (na)
    double* col_sum = row_sum + na;   // (nb)
    double* b_square = col_sum + nb;  // (nb) one coordinate of b, squared
    // row and column sums of H
    for (int j = 0; j < nb; ++j) col_sum[j] = 0.0;
    double total = 0.0;
    for (int i = 0; i < na; ++i) {
        const double* h = H + i * ldh;
        row_sum[i] = dsum(nb, h);
        total += row_sum[i];
        for (int j = 0; j < nb; ++j) col_sum[j] += h[j];
    }
    grad[0] += total;
    // sum_ij H_ij (a_id - b_jd)^2 = sum_i a_id^2 row_i + sum_j b_jd^2 col_j - 2 sum_i a_id (H b)_id
    dgemm_nt(na, dim, nb, H, ldh, b.cols.data(), b.ld, HB, dim, false);
    for (int d = 0; d < dim; ++d) {
        double a_side = 0.0;
        for (int i = 0; i < na; ++i) {
            const double ai = a.rows[i * dim + d];
            a_side += ai * (ai * row_sum[i] - 2.0 * HB[i * dim + d]);
        }
        const double* bd = b.cols.data() + d * b.ld;
        for (int j = 0; j < nb; ++j) b_square[j] = bd[j] * bd[j];
        const double b_total = ddot(nb, b_square, col_sum);
        grad[1 + (kern.ard ? d : 0)] += a_side + b_total;
    }
}
