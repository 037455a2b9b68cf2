// diffusion benchmarks for bin/bench (spec bench.md): the reverse chain (N = 5, no gradients)
// of the HIDI denoiser for state 30 + goal 2 -> subgoal 2, at batch 1 (acting) and 128 (the
// critic's target subgoals).
#include <memory>
#include <vector>

#include "bench/bench.h"
#include "core/gemm.h"
#include "core/rng.h"
#include "diffusion/ddpm_sampler.h"
#include "diffusion/denoiser.h"
#include "diffusion/vp_schedule.h"

namespace {

// everything one timed call touches, sized once
struct SampleBench {
    ParamStore params;
    Denoiser net;
    DdpmSampler sampler;
    Rng rng{7};
    std::vector<float> cond;   // (batch x 32)
    std::vector<float> x;      // (batch x 2)
};

BenchRun diffusion_sample(int batch) {
    const int steps = 5;
    auto b = std::make_shared<SampleBench>();
    DenoiserConfig config;
    config.x_dim = 2;
    config.cond_dim = 30 + 2;
    config.steps = steps;
    b->net = Denoiser(config, &b->params);
    Rng init(1);
    b->net.init_default(b->params.values(), &init);
    b->sampler = DdpmSampler(b->net, VpSchedule(steps), batch, SamplerMode::acting);
    b->cond.resize(size_t(batch) * config.cond_dim);
    b->x.resize(size_t(batch) * config.x_dim);
    for (float& v : b->cond) v = init.uniform(-1.0f, 1.0f);

    BenchRun run;
    run.step = [b, batch]() {
        b->sampler.sample(b->params.values(), b->cond.data(), batch, &b->rng, b->x.data());
    };
    // multiply-adds per call of the denoiser: time MLP 16*32 + 32*16, trunk
    // (2 + 16 + 32)*256 + 2 * 256*256 + 256*2, per row
    const double row_macs = 16.0 * 32 + 32 * 16 + 50.0 * 256 + 2.0 * 256 * 256 + 256.0 * 2;
    run.flops = 2.0 * row_macs * batch * steps;
    run.extra = []() { return std::string(" kernel=") + gemm_kernel_name(); };
    return run;
}

BenchRun diffusion_sample_b1_n5() { return diffusion_sample(1); }
BenchRun diffusion_sample_b128_n5() { return diffusion_sample(128); }

}  // namespace

void add_diffusion_benches(std::vector<Benchmark>& out) {
    out.push_back({"diffusion_sample_b1_n5", diffusion_sample_b1_n5});
    out.push_back({"diffusion_sample_b128_n5", diffusion_sample_b128_n5});
}
