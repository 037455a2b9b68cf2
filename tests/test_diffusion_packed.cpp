// The acting path on packed parameters gives the bits of the training path: transpose_weights
// against plain loops; packed_linear_forward against nn's linear_forward for every gemm kernel
// family this CPU has, batch 1 (the dedicated kernel) and larger batches, shapes of the
// denoiser, odd ones and more inputs than one gemm k block holds; PackedMlp against
// Mlp::forward (Mish, ReLU and tanh networks); ActingDenoiser (weights in place and packed)
// against Denoiser::forward at every step index; both acting samplers against the
// differentiable one, at batch 1 and as rows of batch 128 of the full-size network, and
// prepare + sample_prepared against sample. Packing, forwards and samples allocate nothing.
#include <cstdio>
#include <cstring>
#include <vector>

#include "core/gemm.h"
#include "core/rng.h"
#include "diffusion/ddpm_sampler.h"
#include "diffusion/acting_denoiser.h"
#include "diffusion/packed_linear.h"
#include "diffusion/packed_mlp.h"
#include "nn/linear.h"
#include "tests/alloc_counter.h"
#include "tests/check.h"

namespace {

std::vector<float> random_vector(size_t n, float scale, Rng* rng) {
    std::vector<float> v(n);
    for (float& x : v) x = scale * rng->uniform(-1.0f, 1.0f);
    return v;
}

bool same_bits(const float* a, const float* b, size_t n) {
    for (size_t k = 0; k < n; ++k)
        if (a[k] != b[k]) return false;
    return true;
}

void transpose_matches_loops() {
    Rng rng(3);
    const int shapes[][2] = {{256, 256}, {256, 50}, {2, 256}, {37, 19}, {16, 16}, {33, 48}, {1, 1}};
    for (const auto& s : shapes) {
        const int out = s[0], in = s[1];
        for (int pad : {0, 5}) {
            const int ldw = out + pad;
            const std::vector<float> W = random_vector(size_t(out) * in, 1.0f, &rng);
            std::vector<float> wt(size_t(in) * ldw, -7.0f);
            transpose_weights(W.data(), out, in, wt.data(), ldw);
            for (int p = 0; p < in; ++p)
                for (int j = 0; j < ldw; ++j)
                    CHECK(wt[size_t(p) * ldw + j] == (j < out ? W[size_t(j) * in + p] : -7.0f));
        }
    }
}

// packed_linear_forward equals linear_forward bit for bit under the active gemm family
void linear_matches(const char* family, Rng* rng) {
    // in = kGemmKBlockMax: the batch-1 kernel's largest; past it, gemm's blocks
    const int shapes[][2] = {{50, 256}, {256, 256}, {256, 2}, {16, 32}, {32, 16}, {19, 37},
                             {kGemmKBlockMax, 300}, {kGemmKBlockMax + 80, 24}, {1, 1}};
    for (const auto& s : shapes) {
        const int in = s[0], out = s[1];
        const std::vector<float> W = random_vector(size_t(out) * in, 0.2f, rng);
        const std::vector<float> b = random_vector(size_t(out), 1.0f, rng);
        std::vector<float> wt(size_t(in) * out);
        transpose_weights(W.data(), out, in, wt.data(), out);
        for (int B : {1, 2, 13, 128}) {
            const std::vector<float> x = random_vector(size_t(B) * in, 1.0f, rng);
            std::vector<float> want(size_t(B) * out), got(size_t(B) * out);
            linear_forward(x.data(), W.data(), b.data(), B, in, out, want.data());
            packed_linear_forward(x.data(), wt.data(), out, b.data(), B, in, out, got.data());
            CHECK(same_bits(got.data(), want.data(), want.size()));
            // the last row alone, as a batch-1 call computes it: with the bits of the family gemm
            // runs one row with (under amx_bf16x3, avx512's)
            const char* row_family = gemm_kernel_name_for(1, out, in);
            if (std::strcmp(row_family, gemm_kernel_name_for(B, out, in)) != 0) {
                CHECK(gemm_force_kernel(row_family));
                linear_forward(x.data(), W.data(), b.data(), B, in, out, want.data());
                CHECK(gemm_force_kernel(family));
            }
            packed_linear_forward(x.data() + size_t(B - 1) * in, wt.data(), out, b.data(), 1, in, out, got.data());
            CHECK(same_bits(got.data(), want.data() + size_t(B - 1) * out, size_t(out)));
        }
    }
    std::printf("packed linear (%s): same bits as linear_forward\n", family);
}

void mlp_matches(Rng* rng) {
    struct Net {
        std::vector<int> sizes;
        Activation hidden, output;
    };
    const Net nets[] = {{{50, 256, 256, 256, 2}, Activation::mish, Activation::none},
                        {{32, 300, 300, 8}, Activation::relu, Activation::tanh},
                        {{7, 5, 3}, Activation::none, Activation::tanh}};
    for (const Net& n : nets) {
        ParamStore store;
        store.reserve(3);   // the network's range does not start at 0
        Mlp net(n.sizes, n.hidden, n.output, &store);
        net.init_default(store.values(), rng);
        const int B = 7;
        MlpTape tape(net, B);
        PackedMlp packed(net, B);
        const std::vector<float> x = random_vector(size_t(B) * net.in_dim(), 2.0f, rng);
        for (int rows : {1, B}) {
            const float* want = net.forward(store.values(), x.data(), rows, &tape);
            const long before = allocation_count();
            packed.pack(store.values());
            const float* got = packed.forward(x.data(), rows);
            CHECK(allocation_count() == before);
            CHECK(same_bits(got, want, size_t(rows) * net.out_dim()));
        }
    }
    std::printf("packed mlp: same bits as Mlp::forward\n");
}

void denoiser_matches(Rng* rng) {
    for (const DenoiserConfig& config : {DenoiserConfig{2, 32, 256, 16, 5}, DenoiserConfig{3, 5, 16, 8, 7}}) {
        ParamStore store;
        Denoiser net(config, &store);
        net.init_default(store.values(), rng);
        const int B = 5;
        DenoiserTape tape(net, B);
        ActingDenoiser in_place(net, B, DenoiserWeights::in_place), packed(net, B, DenoiserWeights::packed);
        const std::vector<float> x = random_vector(size_t(B) * config.x_dim, 1.0f, rng);
        const std::vector<float> cond = random_vector(size_t(B) * config.cond_dim, 3.0f, rng);
        std::vector<int> steps(static_cast<size_t>(B));
        for (int i = 0; i < config.steps; ++i) {
            for (int& s : steps) s = i;
            for (int rows : {1, B}) {
                const float* want = net.forward(store.values(), x.data(), steps.data(), cond.data(), rows, &tape);
                for (ActingDenoiser* act : {&in_place, &packed}) {
                    const long before = allocation_count();
                    act->set_params(store.values());
                    const float* got = act->forward(x.data(), i, cond.data(), rows);
                    CHECK(allocation_count() == before);
                    CHECK(same_bits(got, want, size_t(rows) * config.x_dim));
                }
            }
        }
    }
    std::printf("acting denoiser: same bits as Denoiser::forward at every step\n");
}

// the full-size network: both acting modes and differentiable give the same sample, each row
// of a batch-128 sample is the batch-1 sample of its noises (in both acting modes), and a
// prepared sampler draws and samples as sample() does
void sampler_matches(Rng* rng) {
    const DenoiserConfig config{2, 32, 256, 16, 5};
    ParamStore store;
    Denoiser net(config, &store);
    net.init_default(store.values(), rng);
    const VpSchedule schedule(5);
    const int B = 128, G = config.x_dim;
    DdpmSampler acting(net, schedule, B, SamplerMode::acting);
    DdpmSampler packed(net, schedule, B, SamplerMode::acting_packed);
    DdpmSampler deciding(net, schedule, 1, SamplerMode::acting_packed);
    DdpmSampler acting_one(net, schedule, 1, SamplerMode::acting);
    DdpmSampler recorded(net, schedule, B, SamplerMode::differentiable);
    const std::vector<float> cond = random_vector(size_t(B) * config.cond_dim, 3.0f, rng);
    std::vector<float> noise(size_t(acting.noise_size(B)));
    for (float& v : noise) v = rng->normal();
    std::vector<float> x_act(size_t(B) * G), x_rec(size_t(B) * G), x_packed(size_t(B) * G);
    acting.sample_with_noise(store.values(), cond.data(), B, noise.data(), x_act.data());
    packed.sample_with_noise(store.values(), cond.data(), B, noise.data(), x_packed.data());
    recorded.sample_with_noise(store.values(), cond.data(), B, noise.data(), x_rec.data());
    CHECK(same_bits(x_act.data(), x_rec.data(), x_act.size()));
    CHECK(same_bits(x_packed.data(), x_rec.data(), x_act.size()));
    const int N = schedule.steps;
    for (int r : {0, 1, 77, B - 1}) {
        // row r's noises in the batch-1 layout: block k of the batch holds row r at k * B * G + r * G
        std::vector<float> row_noise(size_t(N) * G);
        for (int k = 0; k < N; ++k)
            for (int d = 0; d < G; ++d) row_noise[size_t(k) * G + d] = noise[size_t(k) * B * G + size_t(r) * G + d];
        float x1[2], x2[2];
        deciding.sample_with_noise(store.values(), cond.data() + size_t(r) * config.cond_dim, 1, row_noise.data(), x1);
        acting_one.sample_with_noise(store.values(), cond.data() + size_t(r) * config.cond_dim, 1, row_noise.data(), x2);
        CHECK(same_bits(x1, x_act.data() + size_t(r) * G, size_t(G)));
        CHECK(same_bits(x2, x_act.data() + size_t(r) * G, size_t(G)));
    }
    // prepared once: the same draws and samples as sample(), nothing allocated
    Rng a(5), b(5);
    float xa[2], xb[2];
    const long before = allocation_count();
    deciding.prepare(store.values());
    for (int call = 0; call < 4; ++call) {
        deciding.sample_prepared(cond.data(), 1, &a, xa);
        acting.sample(store.values(), cond.data(), 1, &b, xb);
        CHECK(same_bits(xa, xb, 2));
    }
    CHECK(allocation_count() == before);
    CHECK(a.next_u64() == b.next_u64());
    std::printf("acting sampler: same bits as the differentiable one, batch 1 rows of batch 128\n");
}

}  // namespace

int main() {
    transpose_matches_loops();
    Rng rng(17);
    const char* detected = gemm_kernel_name();
    for (const char* family : {"avx512", "avx2", "portable", "amx_bf16x3"}) {
        if (!gemm_kernel_supported(family)) continue;
        CHECK(gemm_force_kernel(family));
        linear_matches(family, &rng);
    }
    CHECK(gemm_force_kernel(detected));
    mlp_matches(&rng);
    denoiser_matches(&rng);
    sampler_matches(&rng);
    return 0;
}
