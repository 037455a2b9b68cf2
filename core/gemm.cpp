// Public GEMM entry points: pick the kernel family for this CPU once, size the pack workspace,
// choose the thread count, and hand the strided product to the blocked driver.
#include "core/gemm.h"

#include <cstring>
#include <vector>

#include "core/gemm_internal.h"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace {

enum class GemmKernel { portable, avx2, avx512 };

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

// register tile of a kernel family: rows (MR) and columns (NR)
void tile_shape(GemmKernel kernel, int* mr, int* nr) {
    switch (kernel) {
        case GemmKernel::avx512: *mr = kGemmMrAvx512, *nr = kGemmNrAvx512; break;
        case GemmKernel::avx2: *mr = kGemmMrAvx2, *nr = kGemmNrAvx2; break;
        default: *mr = kGemmMrPortable, *nr = kGemmNrPortable; break;
    }
}

// products below this many multiply-adds run on one thread: forking costs more than it saves
constexpr double kParallelMinMacs = 2.0e6;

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
    const GemmKernel kernel = active_kernel();
    // the pack workspaces grow to the largest product seen by this thread, then are reused
    thread_local std::vector<float> a_pack, b_pack;
    int mr, nr;
    tile_shape(kernel, &mr, &nr);
    const size_t a_need = size_t((g.m + mr - 1) / mr) * mr * size_t(g.k);
    if (a_pack.size() < a_need) a_pack.resize(a_need);
    g.a_pack = a_pack.data();
    if (g.b_cs != 1) {
        const size_t b_need = size_t((g.n + nr - 1) / nr) * nr * size_t(g.k);
        if (b_pack.size() < b_need) b_pack.resize(b_need);
        g.b_pack = b_pack.data();
    }
    g.threads = threads_for(g.m, g.n, g.k);
    switch (kernel) {
#if defined(__x86_64__)
        case GemmKernel::avx512: gemm_blocked_avx512(g); break;
        case GemmKernel::avx2: gemm_blocked_avx2(g); break;
#endif
        default: gemm_blocked_portable(g); break;
    }
}

}  // namespace

void gemm_nn(int m, int n, int k, const float* A, int lda, const float* B, int ldb, float* C,
             int ldc, bool accumulate) {
    run(GemmArgs{m, n, k, A, lda, 1, B, ldb, 1, C, ldc, accumulate, nullptr, nullptr, 1});
}

void gemm_nt(int m, int n, int k, const float* A, int lda, const float* B, int ldb, float* C,
             int ldc, bool accumulate) {
    run(GemmArgs{m, n, k, A, lda, 1, B, 1, ldb, C, ldc, accumulate, nullptr, nullptr, 1});
}

void gemm_tn(int m, int n, int k, const float* A, int lda, const float* B, int ldb, float* C,
             int ldc, bool accumulate) {
    run(GemmArgs{m, n, k, A, 1, lda, B, ldb, 1, C, ldc, accumulate, nullptr, nullptr, 1});
}

const char* gemm_kernel_name() {
    switch (active_kernel()) {
        case GemmKernel::avx512: return "avx512";
        case GemmKernel::avx2: return "avx2";
        default: return "portable";
    }
}

namespace {

// the family of that name if this CPU can run it
bool supported_kernel(const char* name, GemmKernel* out) {
    GemmKernel want;
    if (!std::strcmp(name, "avx512")) want = GemmKernel::avx512;
    else if (!std::strcmp(name, "avx2")) want = GemmKernel::avx2;
    else if (!std::strcmp(name, "portable")) want = GemmKernel::portable;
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
