// Public GEMM entry points: pick the kernel family for this CPU once, size the pack workspace,
// choose the thread count, and hand the strided product to the blocked driver.
#include "core/gemm.h"

#include <cstdint>
#include <cstring>
#include <vector>

#include "core/gemm_internal.h"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace {

// the float32 families in rising order (each implies the ones below), then the opt-in bf16x3 one
enum class GemmKernel { portable, avx2, avx512, amx_bf16x3 };

GemmKernel detect_kernel() {
#if defined(__x86_64__) && defined(__GNUC__)
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
        __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq"))
        return GemmKernel::avx512;
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return GemmKernel::avx2;
#endif
    return GemmKernel::portable;
}

GemmKernel& active_kernel() {
    static GemmKernel kernel = detect_kernel();
    return kernel;
}

// The AMX family's smallest product: narrower or shorter ones run the AVX-512 family, which is
// faster at them. Its tiles pad m, n and k to 32, and it splits both operands on every call.
// Measured with one thread (AVX-512 time / AMX time, m x n x k): 300 x 1 x 300 0.28,
// 8 x 128 x 300 0.29, 300 x 32 x 300 0.96, 300 x 128 x 16 0.88; from 300 x 64 x 300 1.30,
// 64 x 128 x 300 1.22, 300 x 128 x 24 1.17.
constexpr int kAmxMinRowsCols = 64;
constexpr int kAmxMinDepth = 24;

// the family that computes a product of this shape
GemmKernel kernel_for(int m, int n, int k) {
    const GemmKernel kernel = active_kernel();
    if (kernel == GemmKernel::amx_bf16x3 && (m < kAmxMinRowsCols || n < kAmxMinRowsCols || k < kAmxMinDepth))
        return GemmKernel::avx512;
    return kernel;
}

const char* family_name(GemmKernel kernel) {
    switch (kernel) {
        case GemmKernel::avx512: return "avx512";
        case GemmKernel::avx2: return "avx2";
        case GemmKernel::amx_bf16x3: return "amx_bf16x3";
        default: return "portable";
    }
}

// columns of a packed B panel (the register tile's NR) of a kernel family; 0 for the AMX
// family, which splits its operands into buffers of its own and needs no pack workspace
int panel_width(GemmKernel kernel) {
    switch (kernel) {
        case GemmKernel::avx512: return kGemmNrAvx512;
        case GemmKernel::avx2: return kGemmNrAvx2;
        case GemmKernel::amx_bf16x3: return 0;
        default: return kGemmNrPortable;
    }
}

// products below this many multiply-adds run on one thread: forking costs more than it saves
// (a first layer's 300 x 128 x 40, 1.5e6, is worth splitting: measured 2% on
// diffusion_sample_b128_n5 and diffusion_actor_update_b128_n5 with 2 threads against 2e6)
constexpr double kParallelMinMacs = 0.5e6;

int threads_for(int m, int n, int k) {
#ifdef _OPENMP
    if (double(m) * n * k < kParallelMinMacs || omp_in_parallel()) return 1;
    return omp_get_max_threads();
#else
    (void)m, (void)n, (void)k;
    return 1;
#endif
}

void run(GemmArgs g) {
    const GemmKernel kernel = kernel_for(g.m, g.n, g.k);
    g.threads = threads_for(g.m, g.n, g.k);
    // the pack workspace grows to the largest need seen by this thread, then is reused: one
    // (k x NR) panel when serial, every panel of B when threaded; it starts on a cache line, so
    // the kernels' loads of packed rows never straddle two lines
    thread_local std::vector<float> b_pack;
    const int nr = panel_width(kernel);
    if (g.b_cs != 1 && nr > 0) {
        const size_t panels = g.threads > 1 ? size_t((g.n + nr - 1) / nr) : 1;
        const size_t need = panels * nr * size_t(g.k > 0 ? g.k : 0);
        constexpr size_t slack = kGemmPackAlign / sizeof(float);
        if (b_pack.size() < need + slack) b_pack.resize(need + slack);
        const uintptr_t at = reinterpret_cast<uintptr_t>(b_pack.data());
        const uintptr_t aligned = (at + kGemmPackAlign - 1) & ~uintptr_t(kGemmPackAlign - 1);
        g.b_pack = b_pack.data() + (aligned - at) / sizeof(float);
    }
    switch (kernel) {
#if defined(__x86_64__)
        case GemmKernel::avx512: gemm_blocked_avx512(g); break;
        case GemmKernel::avx2: gemm_blocked_avx2(g); break;
#endif
#if defined(__x86_64__) && defined(__linux__)
        case GemmKernel::amx_bf16x3: gemm_amx_bf16x3(g); break;
#endif
        default: gemm_blocked_portable(g); break;
    }
}

}  // namespace

void gemm_nn(int m, int n, int k, const float* A, int lda, const float* B, int ldb, float* C,
             int ldc, bool accumulate) {
    run(GemmArgs{m, n, k, A, lda, 1, B, ldb, 1, C, ldc, accumulate, nullptr, 1, nullptr});
}

void gemm_nt(int m, int n, int k, const float* A, int lda, const float* B, int ldb, float* C,
             int ldc, bool accumulate) {
    run(GemmArgs{m, n, k, A, lda, 1, B, 1, ldb, C, ldc, accumulate, nullptr, 1, nullptr});
}

void gemm_tn(int m, int n, int k, const float* A, int lda, const float* B, int ldb, float* C,
             int ldc, bool accumulate) {
    run(GemmArgs{m, n, k, A, 1, lda, B, ldb, 1, C, ldc, accumulate, nullptr, 1, nullptr});
}

void gemm_nn(int m, int n, int k, const float* A, int lda, const float* B, int ldb, float* C,
             int ldc, bool accumulate, const GemmEpilogue& epilogue) {
    run(GemmArgs{m, n, k, A, lda, 1, B, ldb, 1, C, ldc, accumulate, nullptr, 1, &epilogue});
}

void gemm_nt(int m, int n, int k, const float* A, int lda, const float* B, int ldb, float* C,
             int ldc, bool accumulate, const GemmEpilogue& epilogue) {
    run(GemmArgs{m, n, k, A, lda, 1, B, 1, ldb, C, ldc, accumulate, nullptr, 1, &epilogue});
}

void gemm_tn(int m, int n, int k, const float* A, int lda, const float* B, int ldb, float* C,
             int ldc, bool accumulate, const GemmEpilogue& epilogue) {
    run(GemmArgs{m, n, k, A, 1, lda, B, ldb, 1, C, ldc, accumulate, nullptr, 1, &epilogue});
}

const char* gemm_kernel_name() { return family_name(active_kernel()); }

const char* gemm_kernel_name_for(int m, int n, int k) { return family_name(kernel_for(m, n, k)); }

namespace {

// the family of that name if this CPU can run it
bool supported_kernel(const char* name, GemmKernel* out) {
    GemmKernel want;
    if (!std::strcmp(name, "avx512")) want = GemmKernel::avx512;
    else if (!std::strcmp(name, "avx2")) want = GemmKernel::avx2;
    else if (!std::strcmp(name, "portable")) want = GemmKernel::portable;
#if defined(__x86_64__) && defined(__linux__)
    else if (!std::strcmp(name, "amx_bf16x3")) {
        // its operand splitting runs on AVX-512
        if (detect_kernel() != GemmKernel::avx512 || !gemm_amx_permitted()) return false;
        *out = GemmKernel::amx_bf16x3;
        return true;
    }
#endif
    else return false;
    if (int(want) > int(detect_kernel())) return false;   // each family implies the ones below
    *out = want;
    return true;
}

}  // namespace

bool gemm_kernel_supported(const char* name) {
    GemmKernel k;
    return supported_kernel(name, &k);
}

bool gemm_force_kernel(const char* name) {
    GemmKernel k;
    if (!supported_kernel(name, &k)) return false;
    active_kernel() = k;
    return true;
}
