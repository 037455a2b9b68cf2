// Linear layer: forward against double loops; dx, dW, db against central differences of a
// double reference (small layer) and against the exact products in double (a layer wider than
// the GEMM tiles); accumulation into gradients and the skipped outputs.
#include <cmath>
#include <vector>

#include "core/rng.h"
#include "nn/linear.h"
#include "tests/check.h"
#include "tests/nn_reference.h"

namespace {

// y (B x out) = x W^T + b in double
std::vector<double> ref_linear(const std::vector<double>& x, const std::vector<double>& W,
                               const std::vector<double>& b, int B, int in, int out) {
    std::vector<double> y(size_t(B) * out);
    for (int r = 0; r < B; ++r)
        for (int o = 0; o < out; ++o) {
            double s = b[size_t(o)];
            for (int i = 0; i < in; ++i) s += W[size_t(o * in + i)] * x[size_t(r * in + i)];
            y[size_t(r * out + o)] = s;
        }
    return y;
}

// checks forward and backward of one layer shape; fd = use central differences (else the
// exact products in double)
void check_layer(int B, int in, int out, bool fd, Rng* rng) {
    const std::vector<float> x = random_floats(size_t(B) * in, 1.0f, rng);
    const std::vector<float> W = random_floats(size_t(out) * in, 1.0f, rng);
    const std::vector<float> b = random_floats(size_t(out), 1.0f, rng);
    const std::vector<float> dy = random_floats(size_t(B) * out, 1.0f, rng);   // d loss / d y

    // forward: each output is a sum of in + 1 terms of magnitude <= 1, float error << 1e-5
    std::vector<float> y(size_t(B) * out);
    linear_forward(x.data(), W.data(), b.data(), B, in, out, y.data());
    std::vector<double> xd = to_double(x.data(), x.size()), Wd = to_double(W.data(), W.size()),
                        bd = to_double(b.data(), b.size()), dyd = to_double(dy.data(), dy.size());
    const std::vector<double> y_ref = ref_linear(xd, Wd, bd, B, in, out);
    for (size_t i = 0; i < y.size(); ++i) CHECK_NEAR(y[i], y_ref[i], 1e-5 * (1 + in / 16.0));

    // backward, with gradients starting at 0.5 to check that they accumulate
    std::vector<float> dx(x.size()), dW(W.size(), 0.5f), db(b.size(), 0.5f);
    linear_backward(dy.data(), x.data(), W.data(), B, in, out, dx.data(), dW.data(), db.data());

    // reference gradients of loss = sum dy * y
    std::vector<double> dx_ref(x.size()), dW_ref(W.size()), db_ref(b.size());
    if (fd) {
        auto loss = [&]() { return weighted_sum(ref_linear(xd, Wd, bd, B, in, out), dyd); };
        // the loss is affine in every entry: the central difference is exact up to rounding
        for (size_t i = 0; i < x.size(); ++i) dx_ref[i] = central_difference(&xd[i], 1e-3, loss);
        for (size_t i = 0; i < W.size(); ++i) dW_ref[i] = central_difference(&Wd[i], 1e-3, loss);
        for (size_t i = 0; i < b.size(); ++i) db_ref[i] = central_difference(&bd[i], 1e-3, loss);
    } else {
        for (int r = 0; r < B; ++r)
            for (int o = 0; o < out; ++o) {
                const double g = dyd[size_t(r * out + o)];
                db_ref[size_t(o)] += g;
                for (int i = 0; i < in; ++i) {
                    dx_ref[size_t(r * in + i)] += g * Wd[size_t(o * in + i)];
                    dW_ref[size_t(o * in + i)] += g * xd[size_t(r * in + i)];
                }
            }
    }
    // float sums of up to max(B, out) terms of magnitude <= 1
    const double tol = 1e-5 * (1 + (B > out ? B : out) / 16.0);
    for (size_t i = 0; i < dx.size(); ++i) CHECK_NEAR(dx[i], dx_ref[i], tol);
    for (size_t i = 0; i < dW.size(); ++i) CHECK_NEAR(dW[i], 0.5 + dW_ref[i], tol);
    for (size_t i = 0; i < db.size(); ++i) CHECK_NEAR(db[i], 0.5 + db_ref[i], tol);

    // dx alone leaves the parameter gradients alone; parameter gradients alone leave dx alone
    std::vector<float> dx2(x.size(), 7.0f), dW2(W.size(), 0.5f), db2(b.size(), 0.5f);
    linear_backward(dy.data(), x.data(), W.data(), B, in, out, dx2.data(), nullptr, nullptr);
    for (size_t i = 0; i < dx.size(); ++i) CHECK(dx2[i] == dx[i]);
    linear_backward(dy.data(), x.data(), W.data(), B, in, out, nullptr, dW2.data(), db2.data());
    for (size_t i = 0; i < dW.size(); ++i) CHECK(dW2[i] == dW[i]);
    for (size_t i = 0; i < db.size(); ++i) CHECK(db2[i] == db[i]);
}

}  // namespace

int main() {
    Rng rng(2024);
    check_layer(5, 7, 4, true, &rng);
    check_layer(1, 3, 1, true, &rng);
    check_layer(33, 70, 45, false, &rng);
    check_layer(128, 32, 300, false, &rng);
    std::printf("nn linear ok\n");
    return 0;
}
