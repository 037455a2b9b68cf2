// gemm_* benchmarks: the three products of a dense layer at the network's shapes, with the
// chosen fast kernel, and beside it each other kernel family and the reference loop. Besides
// the three 128 x 300 x 300 products: a batch-1 denoiser layer, a HIRO-correction chunk, and the
// forward and input gradient of the 8-output action layer. And fma_peak_avx512 (on CPUs that
// have it): the core's multiply-add ceiling, to set the products' rates against (the AVX2
// kernels' ceiling is half of it: the same two FMA ports, half the lanes).
#include <memory>
#include <string>
#include <vector>

#include "bench/bench.h"
#include "core/gemm.h"
#include "core/rng.h"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

namespace {

using GemmFn = void (*)(int, int, int, const float*, int, const float*, int, float*, int, bool);

struct GemmShape {
    const char* name;
    GemmFn fast, ref;
    int m, n, k;
    bool a_transposed, b_transposed;
};

const GemmShape kShapes[] = {
    {"gemm_nn_128x300x300", gemm_nn, gemm_nn_ref, 128, 300, 300, false, false},
    {"gemm_nt_128x300x300", gemm_nt, gemm_nt_ref, 128, 300, 300, false, true},
    {"gemm_tn_300x300x128", gemm_tn, gemm_tn_ref, 300, 300, 128, true, false},
    {"gemm_nt_1x256x256", gemm_nt, gemm_nt_ref, 1, 256, 256, false, true},
    {"gemm_nt_512x300x300", gemm_nt, gemm_nt_ref, 512, 300, 300, false, true},
    {"gemm_nt_128x8x300", gemm_nt, gemm_nt_ref, 128, 8, 300, false, true},
    {"gemm_nn_128x300x8", gemm_nn, gemm_nn_ref, 128, 300, 8, false, false},
};

// kernel = "" for the one gemm_* picks, a family name to force it, "ref" for the reference loop
BenchRun gemm_run(const GemmShape& s, const std::string& kernel) {
    struct Data {
        std::vector<float> a, b, c;
    };
    auto d = std::make_shared<Data>();
    Rng rng(7);
    d->a.resize(size_t(s.m) * s.k);
    d->b.resize(size_t(s.k) * s.n);
    d->c.resize(size_t(s.m) * s.n);
    for (float& x : d->a) x = rng.uniform(-1, 1);
    for (float& x : d->b) x = rng.uniform(-1, 1);
    const int lda = s.a_transposed ? s.m : s.k;
    const int ldb = s.b_transposed ? s.k : s.n;
    const GemmFn fn = kernel == "ref" ? s.ref : s.fast;
    BenchRun run;
    run.flops = 2.0 * s.m * s.n * s.k;
    const std::string chosen = gemm_kernel_name();
    if (!kernel.empty() && kernel != "ref") gemm_force_kernel(kernel.c_str());
    run.step = [d, s, fn, lda, ldb] {
        fn(s.m, s.n, s.k, d->a.data(), lda, d->b.data(), ldb, d->c.data(), s.n, false);
    };
    run.extra = [kernel] { return " kernel=" + (kernel.empty() ? std::string(gemm_kernel_name()) : kernel); };
    run.teardown = [chosen] { gemm_force_kernel(chosen.c_str()); };
    return run;
}

#if defined(__x86_64__) && defined(__GNUC__)
// independent multiply-add chains in registers, enough to cover the FMA latency on both ports;
// one call is kFmaIterations steps of every chain
constexpr int kFmaIterations = 100000;
constexpr int kChains = 24;   // of 32 zmm registers
volatile float fma_sink;

__attribute__((target("avx512f"))) void fma_chains_avx512() {
    const __m512 a = _mm512_set1_ps(0.999999f), b = _mm512_set1_ps(1e-6f);
    __m512 acc[kChains];
    #pragma GCC unroll 32
    for (int i = 0; i < kChains; ++i) acc[i] = _mm512_set1_ps(float(i));
    for (int it = 0; it < kFmaIterations; ++it)
        #pragma GCC unroll 32
        for (int i = 0; i < kChains; ++i) acc[i] = _mm512_fmadd_ps(acc[i], a, b);
    float lanes[16], sum = 0.0f;
    for (int i = 0; i < kChains; ++i) {
        _mm512_storeu_ps(lanes, acc[i]);
        for (float v : lanes) sum += v;
    }
    fma_sink = sum;
}

BenchRun fma_peak_avx512() {
    BenchRun run;
    run.flops = 2.0 * kFmaIterations * kChains * 16;
    run.step = fma_chains_avx512;
    return run;
}
#endif

}  // namespace

void add_core_benches(std::vector<Benchmark>& out) {
    for (const GemmShape& s : kShapes) {
        out.push_back({s.name, [s] { return gemm_run(s, ""); }});
        for (const char* kernel : {"avx2", "portable", "ref"})
            if (!std::string(kernel).compare("ref") || gemm_kernel_supported(kernel))
                out.push_back({std::string(s.name) + "_" + kernel, [s, kernel] { return gemm_run(s, kernel); }});
    }
#if defined(__x86_64__) && defined(__GNUC__)
    if (gemm_kernel_supported("avx512")) out.push_back({"fma_peak_avx512", fma_peak_avx512});
#endif
}
