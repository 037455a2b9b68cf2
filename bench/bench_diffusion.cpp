// diffusion benchmarks for bin/bench (spec bench.md): the reverse chain (N = 5, no gradients)
// of the HIDI denoiser for state 30 + goal 2 -> subgoal 2, at batch 1 (acting) and 128 (the
// critic's target subgoals).
//
// Batch 1 times a decision: the chain on parameters packed once (SamplerMode::acting_packed,
// DdpmSampler::prepare), as the high level decides between updates; the extra field
// prepare_us is the median time of that packing, paid once per change of the parameters.
// Batch 128 times the target subgoals' call (SamplerMode::acting: the weights read in place,
// the parameters change every update).
#include <algorithm>
#include <chrono>
#include <cstdio>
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
    b->sampler = DdpmSampler(b->net, VpSchedule(steps), batch,
                             batch == 1 ? SamplerMode::acting_packed : SamplerMode::acting);
    b->cond.resize(size_t(batch) * config.cond_dim);
    b->x.resize(size_t(batch) * config.x_dim);
    for (float& v : b->cond) v = init.uniform(-1.0f, 1.0f);

    BenchRun run;
    if (batch == 1) {
        b->sampler.prepare(b->params.values());
        run.step = [b]() { b->sampler.sample_prepared(b->cond.data(), 1, &b->rng, b->x.data()); };
    } else {
        run.step = [b, batch]() {
            b->sampler.sample(b->params.values(), b->cond.data(), batch, &b->rng, b->x.data());
        };
    }
    // multiply-adds per call of the denoiser: time MLP 16*32 + 32*16, trunk
    // (2 + 16 + 32)*256 + 2 * 256*256 + 256*2, per row
    const double row_macs = 16.0 * 32 + 32 * 16 + 50.0 * 256 + 2.0 * 256 * 256 + 256.0 * 2;
    run.flops = 2.0 * row_macs * batch * steps;
    run.extra = [b, batch]() {
        std::string fields = std::string(" kernel=") + gemm_kernel_name();
        if (batch > 1) return fields;
        std::vector<double> us;
        for (int rep = 0; rep < 21; ++rep) {
            const auto t0 = std::chrono::steady_clock::now();
            b->sampler.prepare(b->params.values());
            us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
        }
        std::nth_element(us.begin(), us.begin() + 10, us.end());
        char text[48];
        std::snprintf(text, sizeof text, " prepare_us=%.2f", us[10]);
        return fields + text;
    };
    return run;
}

BenchRun diffusion_sample_b1_n5() { return diffusion_sample(1); }
BenchRun diffusion_sample_b128_n5() { return diffusion_sample(128); }

}  // namespace

void add_diffusion_benches(std::vector<Benchmark>& out) {
    out.push_back({"diffusion_sample_b1_n5", diffusion_sample_b1_n5});
    out.push_back({"diffusion_sample_b128_n5", diffusion_sample_b128_n5});
}
