// sgpr_* benchmarks (spec bench.md): caching the SGPR posterior for n = 2048 points of D = 30
// inputs and 2 outputs at fixed hyperparameters (Kuu, Kuf, L, A, LB, c, the bound and the
// prediction cache), and batched prediction of mean and variance, M = 64 and 256 inducing
// inputs. Inputs are standard normal, as in the PyTorch peer (ell = 2, sf2 = 1, sn2 = 0.01,
// jitter 1e-6).
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "bench/bench.h"
#include "core/rng.h"
#include "gp/sgpr_bound.h"
#include "gp/sgpr_posterior.h"

namespace {

constexpr int kPoints = 2048, kInputs = 30, kOutputs = 2;

// a fitted posterior and the bound that made it, shared by the step closure
struct GpBench {
    SgprBound bound;
    SgprPosterior post;
    SgprQueryWorkspace ws;
    RbfKernel kernel;
    double log_sn2 = std::log(0.01);
    std::vector<double> queries, mean, var;   // (B x D), (B x G), (B)
};

std::shared_ptr<GpBench> make_bench(int m, int batch) {
    auto b = std::make_shared<GpBench>();
    Rng rng(11);
    std::vector<double> X(size_t(kPoints) * kInputs), Y(size_t(kPoints) * kOutputs),
        Z(size_t(m) * kInputs);
    for (double& v : X) v = rng.normal_double();
    for (double& v : Y) v = rng.normal_double();
    for (double& v : Z) v = rng.normal_double();
    b->kernel = RbfKernel(kInputs, false, 0.0, std::log(2.0));
    b->bound.reserve(kPoints, m, kInputs, kOutputs);
    b->bound.set_data(X.data(), Y.data(), kPoints);
    b->bound.set_inducing(Z.data(), m);
    b->post.reserve(m, kInputs, kOutputs, false);
    b->ws.reserve(m, kInputs, kOutputs);
    double F = 0.0;
    std::string err;
    if (!b->bound.evaluate(b->kernel, b->log_sn2, 1e-6, 1e-2, &b->post, &F, nullptr, &err))
        std::fprintf(stderr, "bench_gp: %s\n", err.c_str());
    b->queries.resize(size_t(batch) * kInputs);
    for (double& v : b->queries) v = rng.normal_double();
    b->mean.resize(size_t(batch) * kOutputs);
    b->var.resize(size_t(batch));
    return b;
}

BenchRun fit_run(int m) {
    auto b = make_bench(m, 1);
    BenchRun run;
    // Kuf, A = L^-1 Kuf and A A^T (lower half)
    run.flops = 2.0 * (double(m) * kPoints * kInputs + double(m) * m * kPoints);
    run.step = [b] {
        double F = 0.0;
        b->bound.evaluate(b->kernel, b->log_sn2, 1e-6, 1e-2, &b->post, &F, nullptr, nullptr);
    };
    return run;
}

BenchRun predict_run(int m, int batch) {
    auto b = make_bench(m, batch);
    BenchRun run;
    // kernel rows, the upper half of the quadratic form, the means
    run.flops = 2.0 * batch * (double(m) * kInputs + 0.5 * m * m + double(m) * kOutputs);
    run.step = [b, batch] {
        b->post.predict(b->queries.data(), batch, b->mean.data(), b->var.data(), true, &b->ws);
    };
    return run;
}

}  // namespace

void add_gp_benches(std::vector<Benchmark>& out) {
    for (int m : {64, 256}) {
        const std::string ms = std::to_string(m);
        out.push_back({"sgpr_fit_n2048_m" + ms, [m] { return fit_run(m); }});
        for (int batch : {1, 128})
            out.push_back({"sgpr_predict_b" + std::to_string(batch) + "_m" + ms,
                           [m, batch] { return predict_run(m, batch); }});
    }
}
