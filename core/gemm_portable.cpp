// Portable micro-kernel (any CPU, any compiler): 4 x 16 tile in plain loops the compiler can
// vectorise for the baseline instruction set.
#include "core/gemm_blocked.h"

namespace {

struct PortableKernel {
    static constexpr int MR = kGemmMrPortable, NR = kGemmNrPortable;
    static void run(int mr, int nr, int kc, const float* a, const float* b, int b_rs, float* c,
                    int ldc, bool accumulate) {
        float acc[MR][NR] = {};
        for (int p = 0; p < kc; ++p) {
            const float* bp = b + p * b_rs;
            float bv[NR];
            for (int j = 0; j < NR; ++j) bv[j] = j < nr ? bp[j] : 0.0f;
            for (int r = 0; r < MR; ++r) {
                const float av = a[p * MR + r];   // packed, zero past mr
                for (int j = 0; j < NR; ++j) acc[r][j] += av * bv[j];
            }
        }
        for (int r = 0; r < mr; ++r)
            for (int j = 0; j < nr; ++j)
                c[r * ldc + j] = accumulate ? c[r * ldc + j] + acc[r][j] : acc[r][j];
    }
};

}  // namespace

void gemm_blocked_portable(const GemmArgs& g) { gemm_blocked<PortableKernel>(g); }
