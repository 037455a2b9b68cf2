// nn benchmarks for bin/bench (spec bench.md): forward + backward of the MLP shape the TD3
// networks use.
#include <memory>
#include <vector>

#include "bench/bench.h"
#include "core/gemm.h"
#include "core/rng.h"
#include "nn/mlp.h"

namespace {

// everything one timed call touches, sized once
struct MlpBench {
    ParamStore params;
    Mlp net;
    MlpTape tape;
    std::vector<float> x;    // (batch x in)
    std::vector<float> dy;   // (batch x out)
};

// forward + backward (parameter gradients, no input gradient) of a 32 -> 300 -> 300 -> 8 ReLU
// MLP at batch 128. Multiply-adds: forward B (32*300 + 300*300 + 300*8); backward twice that
// (dx and dW per layer) minus the first layer's dx, which is not computed.
BenchRun mlp_fwd_bwd_b128_h300() {
    const int batch = 128;
    auto b = std::make_shared<MlpBench>();
    b->net = Mlp({32, 300, 300, 8}, Activation::relu, Activation::none, &b->params);
    Rng rng(1);
    b->net.init_default(b->params.values(), &rng);
    b->tape = MlpTape(b->net, batch);
    b->x.resize(size_t(batch) * 32);
    b->dy.resize(size_t(batch) * 8);
    for (float& v : b->x) v = rng.uniform(-1.0f, 1.0f);
    for (float& v : b->dy) v = rng.uniform(-1.0f, 1.0f);

    BenchRun run;
    run.step = [b]() {
        b->net.forward(b->params.values(), b->x.data(), batch, &b->tape);
        b->net.backward(b->params.values(), b->params.grads(), &b->tape, b->dy.data(), nullptr);
    };
    const double forward_macs = double(batch) * (32 * 300 + 300 * 300 + 300 * 8);
    const double first_dx_macs = double(batch) * 32 * 300;
    run.flops = 2.0 * (3.0 * forward_macs - first_dx_macs);
    run.extra = []() { return std::string(" kernel=") + gemm_kernel_name(); };
    return run;
}

}  // namespace

void add_nn_benches(std::vector<Benchmark>& out) {
    out.push_back({"mlp_fwd_bwd_b128_h300", mlp_fwd_bwd_b128_h300});
}
