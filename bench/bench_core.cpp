// gemm_* benchmarks: the three products of a dense layer at the network's shapes, with the
// chosen fast kernel, and beside it each other kernel family and the reference loop. Besides
// the three 128 x 300 x 300 products: a batch-1 denoiser layer, a HIRO-correction chunk, and the
// forward and input gradient of the 8-output action layer. And fma_peak_avx512 (on CPUs that
// have it): the core's multiply-add ceiling, to set the products' rates against (the AVX2
// kernels' ceiling is half of it: the same two FMA ports, half the lanes); amx_peak_bf16 (on
// CPUs and Linux kernels that allow it): the AMX tile unit's ceiling on bf16 products with float
// sums, the ceiling of the opt-in amx_bf16x3 family (three such products per float product).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "bench/bench.h"
#include "core/gemm.h"
#include "core/rng.h"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif
#if defined(__x86_64__) && defined(__GNUC__) && defined(__linux__)
#define HIDI_BENCH_AMX 1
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

#if HIDI_BENCH_AMX
// one call: kAmxSteps steps of 4 tile products (2 x 2 float accumulator tiles of 16 x 16, each
// += a 16 x 32 bf16 tile times a 32 x 16 one), the four operand tiles reloaded from L1 each step
constexpr int kAmxSteps = 100000;

struct alignas(64) AmxTileConfig {
    uint8_t palette, start_row, reserved[14];
    uint16_t bytes_per_row[16];
    uint8_t rows[16];
};

alignas(64) uint16_t amx_operands[4][16 * 32];   // bf16, set to 1.0 when registered
alignas(64) float amx_sums[16 * 16];

__attribute__((target("amx-tile,amx-bf16"))) void amx_tile_products() {
    AmxTileConfig config{};
    config.palette = 1;
    for (int t = 0; t < 8; ++t) config.rows[t] = 16, config.bytes_per_row[t] = 64;
    _tile_loadconfig(&config);
    _tile_zero(0);
    _tile_zero(1);
    _tile_zero(2);
    _tile_zero(3);
    for (int step = 0; step < kAmxSteps; ++step) {
        _tile_loadd(4, amx_operands[0], 64);
        _tile_loadd(5, amx_operands[1], 64);
        _tile_loadd(6, amx_operands[2], 64);
        _tile_loadd(7, amx_operands[3], 64);
        _tile_dpbf16ps(0, 4, 6);
        _tile_dpbf16ps(1, 4, 7);
        _tile_dpbf16ps(2, 5, 6);
        _tile_dpbf16ps(3, 5, 7);
    }
    _tile_stored(0, amx_sums, 64);
    _tile_release();
}

BenchRun amx_peak_bf16() {
    BenchRun run;
    run.flops = 2.0 * kAmxSteps * 4 * 16 * 16 * 32;
    run.step = amx_tile_products;
    return run;
}
#endif

}  // namespace

void add_core_benches(std::vector<Benchmark>& out) {
    for (const GemmShape& s : kShapes) {
        out.push_back({s.name, [s] { return gemm_run(s, ""); }});
        for (const char* kernel : {"avx2", "portable", "amx_bf16x3", "ref"})
            if (!std::string(kernel).compare("ref") || gemm_kernel_supported(kernel))
                out.push_back({std::string(s.name) + "_" + kernel, [s, kernel] { return gemm_run(s, kernel); }});
    }
#if defined(__x86_64__) && defined(__GNUC__)
    if (gemm_kernel_supported("avx512")) out.push_back({"fma_peak_avx512", fma_peak_avx512});
#endif
#if HIDI_BENCH_AMX
    // where the amx_bf16x3 family runs: the CPU has AMX and Linux granted the tile state
    if (gemm_kernel_supported("amx_bf16x3")) {
        for (auto& tile : amx_operands)
            for (uint16_t& x : tile) x = 0x3F80;   // bf16 1.0
        out.push_back({"amx_peak_bf16", amx_peak_bf16});
    }
#endif
}
