// SparseGp, the model: with every data point an inducing input it is the exact GP on the
// standardised inputs; Adam steps increase the bound (also across warm-started fits); a smooth
// function is predicted accurately from noisy data; a failed Cholesky leaves the previous
// posterior and hyperparameters in place; save/load restores the exact model and optimiser;
// batched and single queries agree bit for bit; results are reproducible from the seed.
#include "core/rng.h"
#include "core/tensor_file.h"
#include "gp/exact_gp.h"
#include "gp/sparse_gp.h"
#include "tests/check.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace {

// f(x) = sin(x0) + 0.5 cos(1.5 x1) + 0.3 x2 for the first output, and 0.8 cos(x0 + x1) for the
// second (inputs past the third are ignored)
void smooth(const double* x, int dim, double* y) {
    const double x2 = dim > 2 ? x[2] : 0.0;
    y[0] = std::sin(x[0]) + 0.5 * std::cos(1.5 * x[1]) + 0.3 * x2;
    y[1] = 0.8 * std::cos(x[0] + x[1]);
}

struct Data {
    int n, dim;
    std::vector<double> X, Y;   // (n x dim), (n x 2)
};

// inputs with per-dimension offsets and scales (so standardisation matters), noisy outputs
Data make_data(int n, int dim, double noise, Rng& rng) {
    Data d{n, dim, std::vector<double>(size_t(n) * dim), std::vector<double>(size_t(n) * 2)};
    for (int i = 0; i < n; ++i) {
        double* x = d.X.data() + i * dim;
        for (int k = 0; k < dim; ++k) x[k] = 2.0 * (k + 1) * (2.0 * rng.uniform_double() - 1.0) + k;
        double clean[2];
        std::vector<double> u(static_cast<size_t>(dim));
        for (int k = 0; k < dim; ++k) u[k] = (x[k] - k) / (k + 1);   // back to [-2, 2]
        smooth(u.data(), dim, clean);
        d.Y[i * 2] = clean[0] + noise * rng.normal_double();
        d.Y[i * 2 + 1] = clean[1] + noise * rng.normal_double();
    }
    return d;
}

std::vector<double> predict_all(SparseGp& gp, const std::vector<double>& Xq, int B) {
    std::vector<double> out(size_t(B) * 3);
    std::vector<double> mean(size_t(B) * 2), var(static_cast<size_t>(B));
    gp.predict(Xq.data(), B, mean.data(), var.data());
    for (int b = 0; b < B; ++b) {
        out[b * 3] = mean[b * 2];
        out[b * 3 + 1] = mean[b * 2 + 1];
        out[b * 3 + 2] = var[b];
    }
    return out;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

}  // namespace

int main() {
    // every data point an inducing input (M >= n, no Lloyd moves, no Adam steps): the exact GP
    {
        Rng drng(21);
        const Data d = make_data(40, 2, 0.05, drng);
        SparseGpConfig cfg;
        cfg.num_inducing = 64;
        cfg.kmeans_iterations = 0;
        cfg.adam_steps = 0;
        cfg.jitter = 1e-12;
        cfg.jitter_max = 1e-6;
        SparseGp gp(2, 2, 40, cfg);
        Rng rng(1);
        std::string err;
        CHECK(gp.fit(d.X.data(), d.Y.data(), d.n, rng, &err));
        CHECK(gp.posterior().m == 40);
        // the exact GP with the same hyperparameters on the same standardised inputs
        std::vector<double> Xs(d.X.size());
        gp.posterior().input.apply(d.X.data(), d.n, Xs.data());
        ExactGp exact;
        CHECK(exact.fit(gp.kernel(), gp.log_sn2(), Xs.data(), d.Y.data(), d.n, 2, &err));
        const double lml = exact.log_marginal_likelihood();
        CHECK_NEAR(gp.last_bound(), lml, 1e-9 * std::fabs(lml));
        Rng qrng(2);
        const double sn2 = std::exp(gp.log_sn2());
        for (int q = 0; q < 30; ++q) {
            double x[2], xs[2];
            x[0] = 5.0 * qrng.uniform_double() - 2.5;
            x[1] = 9.0 * qrng.uniform_double() - 3.5;
            gp.posterior().input.apply(x, 1, xs);
            double me[2], ve = 0.0, ms[2], vs = 0.0;
            exact.predict(xs, me, &ve);
            gp.predict(x, 1, ms, &vs);
            CHECK_NEAR(ms[0], me[0], 1e-8);
            CHECK_NEAR(ms[1], me[1], 1e-8);
            CHECK_NEAR(vs, ve + sn2, 1e-8);
        }
    }

    // Adam increases the bound: from the same start and inducing inputs, and across fits
    {
        Rng drng(22);
        const Data d = make_data(300, 3, 0.1, drng);
        SparseGpConfig none;
        none.num_inducing = 24;
        none.adam_steps = 0;
        SparseGpConfig some = none;
        some.adam_steps = 60;
        SparseGp g0(3, 2, 300, none), g1(3, 2, 300, some);
        Rng r0(5), r1(5);
        std::string err;
        CHECK(g0.fit(d.X.data(), d.Y.data(), d.n, r0, &err));
        CHECK(g1.fit(d.X.data(), d.Y.data(), d.n, r1, &err));
        CHECK(g1.last_bound() > g0.last_bound() + 1.0);
        // warm-started refits on the same data and inducing inputs keep climbing
        double prev = g1.last_bound();
        for (int f = 0; f < 3; ++f) {
            Rng r(5);
            CHECK(g1.fit(d.X.data(), d.Y.data(), d.n, r, &err));
            CHECK(g1.last_bound() > prev);
            prev = g1.last_bound();
        }
        // the noise bound holds
        CHECK(g1.log_sn2() >= std::log(1e-4) - 1e-12);
    }

    // a smooth function from noisy data, predicted on fresh points
    {
        Rng drng(23);
        const Data d = make_data(600, 3, 0.05, drng);
        SparseGpConfig cfg;
        cfg.num_inducing = 64;
        cfg.adam_steps = 150;
        cfg.ard = true;
        SparseGp gp(3, 2, 600, cfg);
        Rng rng(6);
        std::string err;
        CHECK(gp.fit(d.X.data(), d.Y.data(), d.n, rng, &err));
        const int B = 200;
        Rng qrng(7);
        const Data q = make_data(B, 3, 0.0, qrng);   // noise-free targets
        std::vector<double> mean(size_t(B) * 2), var(static_cast<size_t>(B));
        gp.predict(q.X.data(), B, mean.data(), var.data(), false);
        double se = 0.0, sv = 0.0, sy = 0.0;
        for (int i = 0; i < 2 * B; ++i) {
            se += (mean[i] - q.Y[i]) * (mean[i] - q.Y[i]);
            sy += q.Y[i] * q.Y[i];
        }
        for (double v : var) sv += v;
        const double rmse = std::sqrt(se / (2 * B)), rms = std::sqrt(sy / (2 * B));
        CHECK(rmse < 0.08 * rms);
        // confident inside the data, compared with the prior
        CHECK(sv / B < 0.05 * gp.kernel().sf2());
    }

    // a failed first fit leaves the model as new: the next fit starts from its own data
    {
        Rng drng(27);
        const Data d = make_data(100, 3, 0.1, drng);
        Data bad = d;
        bad.X[5] = std::numeric_limits<double>::quiet_NaN();
        bad.Y[3] = std::numeric_limits<double>::quiet_NaN();
        SparseGpConfig cfg;
        cfg.num_inducing = 16;
        SparseGp g(3, 2, 100, cfg), fresh(3, 2, 100, cfg);
        Rng r0(3), r1(3), r2(3);
        std::string err;
        CHECK(!g.fit(bad.X.data(), bad.Y.data(), bad.n, r0, &err));
        CHECK(!g.fitted() && g.kernel().log_sf2 == 0.0 && g.log_sn2() == 0.0);
        CHECK(g.fit(d.X.data(), d.Y.data(), d.n, r1, &err));
        CHECK(fresh.fit(d.X.data(), d.Y.data(), d.n, r2, &err));
        CHECK(g.last_bound() == fresh.last_bound());
    }

    // a failed Cholesky (non-finite inputs) keeps the previous posterior and hyperparameters
    {
        Rng drng(24);
        const Data d = make_data(200, 3, 0.1, drng);
        SparseGpConfig cfg;
        cfg.num_inducing = 32;
        SparseGp gp(3, 2, 200, cfg);
        Rng rng(8);
        std::string err;
        // before any fit: the prior of the initial hyperparameters, sf2 + sn2 = 1 + 1
        {
            double m[2], v = 0.0;
            gp.predict(d.X.data(), 1, m, &v);
            CHECK(!gp.fitted() && m[0] == 0.0 && m[1] == 0.0 && v == 2.0);
        }
        CHECK(gp.fit(d.X.data(), d.Y.data(), d.n, rng, &err));
        const std::vector<double> before = predict_all(gp, d.X, 50);
        const double bound = gp.last_bound(), log_sn2 = gp.log_sn2(), log_sf2 = gp.kernel().log_sf2;
        const double log_ell = gp.kernel().log_ell[0];
        Data bad = d;
        bad.X[7 * 3 + 1] = std::numeric_limits<double>::quiet_NaN();
        CHECK(!gp.fit(bad.X.data(), bad.Y.data(), bad.n, rng, &err));
        CHECK(err.find("cholesky") != std::string::npos);
        CHECK(gp.fitted());
        CHECK(same_bits(predict_all(gp, d.X, 50), before));
        CHECK(gp.last_bound() == bound && gp.log_sn2() == log_sn2);
        CHECK(gp.kernel().log_sf2 == log_sf2 && gp.kernel().log_ell[0] == log_ell);
        // bad sizes are refused too
        CHECK(!gp.fit(d.X.data(), d.Y.data(), 0, rng, &err));
        CHECK(!gp.fit(d.X.data(), d.Y.data(), 201, rng, &err));
        CHECK(err.find("201") != std::string::npos);
        CHECK(same_bits(predict_all(gp, d.X, 50), before));
    }

    // save/load: the same predictions, and the same next fit (optimiser state included)
    {
        Rng drng(25);
        const Data d = make_data(250, 4, 0.1, drng);
        SparseGpConfig cfg;
        cfg.num_inducing = 40;
        cfg.ard = true;
        SparseGp a(4, 2, 250, cfg), b(4, 2, 250, cfg);
        Rng rng(9);
        std::string err;
        CHECK(a.fit(d.X.data(), d.Y.data(), d.n, rng, &err));
        TensorFileWriter w;
        a.save("gp", &w);
        const std::vector<uint8_t> bytes = w.serialize();
        TensorFile f;
        CHECK(f.parse(bytes.data(), bytes.size(), &err));
        CHECK(b.load(f, "gp", &err));
        CHECK(b.fitted());
        CHECK(same_bits(predict_all(a, d.X, 60), predict_all(b, d.X, 60)));
        Rng ra(10), rb(10);
        CHECK(a.fit(d.X.data(), d.Y.data(), d.n, ra, &err));
        CHECK(b.fit(d.X.data(), d.Y.data(), d.n, rb, &err));
        CHECK(same_bits(predict_all(a, d.X, 60), predict_all(b, d.X, 60)));
        CHECK(a.last_bound() == b.last_bound());
        // a model of another shape refuses the file, naming what differs, and stays as it was
        SparseGp other(3, 2, 250, cfg);
        CHECK(!other.load(f, "gp", &err));
        CHECK(!other.fitted());
        SparseGpConfig shared = cfg;
        shared.ard = false;
        SparseGp c(4, 2, 250, shared);
        CHECK(!c.load(f, "gp", &err));
        CHECK(err.find("gp/hyper") != std::string::npos);
    }

    // reproducible from the seed; a batch equals its queries one at a time; a constant input
    {
        Rng drng(26);
        Data d = make_data(300, 3, 0.1, drng);
        for (int i = 0; i < d.n; ++i) d.X[i * 3 + 2] = 4.0;   // e.g. a fixed goal coordinate
        SparseGpConfig cfg;
        cfg.num_inducing = 48;
        SparseGp a(3, 2, 300, cfg), b(3, 2, 300, cfg);
        Rng ra(11), rb(11);
        std::string err;
        CHECK(a.fit(d.X.data(), d.Y.data(), d.n, ra, &err));
        CHECK(b.fit(d.X.data(), d.Y.data(), d.n, rb, &err));
        CHECK(a.posterior().input.std[2] == 1.0);
        const int B = 150;   // more than one chunk of the query workspace
        const std::vector<double> batch = predict_all(a, d.X, B);
        CHECK(same_bits(batch, predict_all(b, d.X, B)));
        for (int q = 0; q < B; ++q) {
            double m[2], v = 0.0;
            a.predict(d.X.data() + q * 3, 1, m, &v);
            CHECK(m[0] == batch[q * 3] && m[1] == batch[q * 3 + 1] && v == batch[q * 3 + 2]);
        }
    }

    std::printf("gp sparse ok\n");
    return 0;
}
