// Portable micro-kernel (any CPU, any compiler): 4 x 16 tile in plain loops the compiler can
// vectorise for the baseline instruction set.
#include "core/gemm_blocked.h"

namespace {

struct PortableKernel {
    static constexpr int MR = kGemmMrPortable, NR = kGemmNrPortable;
    static constexpr int MV = MR;   // rows of one gemv call

    // C (mr x nr) [+]= A (mr x kc) B (kc x nr), nr == NR unless kEdge
    template <ALayout L, bool kEdge>
    static void tile(int mr, int nr, int kc, const float* a, int lda, const float* b, int b_rs,
                     float* c, int ldc, bool accumulate, const TileEpilogue* ep) {
        float acc[MR][NR] = {};
        for (int p = 0; p < kc; ++p) {
            const float* bp = b + p * b_rs;
            float bv[NR];
            for (int j = 0; j < NR; ++j) bv[j] = !kEdge || j < nr ? bp[j] : 0.0f;
            for (int r = 0; r < MR; ++r) {
                // rows past mr are computed from zero and never stored
                const float av = r >= mr ? 0.0f : L == ALayout::rows ? a[r * lda + p] : a[p * lda + r];
                for (int j = 0; j < NR; ++j) acc[r][j] += av * bv[j];
            }
        }
        for (int r = 0; r < mr; ++r)
            for (int j = 0; j < nr; ++j) {
                float out = accumulate ? c[r * ldc + j] + acc[r][j] : acc[r][j];
                if (ep) {
                    if (ep->row_bias) out = ep->row_bias[r] + out;
                    if (ep->col_bias) out = ep->col_bias[j] + out;
                    if (ep->relu) out = out > 0.0f ? out : 0.0f;
                    if (ep->gate) out = ep->gate[size_t(r) * ep->ld_gate + j] > 0.0f ? out : 0.0f;
                    if (ep->scale) out = out * ep->scale[size_t(r) * ep->ld_scale + j];
                }
                c[r * ldc + j] = out;
            }
    }

    template <ALayout L>
    static void run(int mr, int nr, int kc, const float* a, int lda, const float* b, int b_rs,
                    float* c, int ldc, bool accumulate, const TileEpilogue* ep) {
        if (nr == NR) tile<L, false>(mr, nr, kc, a, lda, b, b_rs, c, ldc, accumulate, ep);
        else tile<L, true>(mr, nr, kc, a, lda, b, b_rs, c, ldc, accumulate, ep);
    }

    // c (mr rows, stride ldc) [+]= A (mr x kc) b, b[p * b_rs], as tile computes one column
    template <ALayout L>
    static void gemv(int mr, int kc, const float* a, int lda, const float* b, int b_rs, float* c,
                     int ldc, bool accumulate) {
        float acc[MV] = {};
        for (int p = 0; p < kc; ++p) {
            const float bv = b[size_t(p) * b_rs];
            for (int r = 0; r < mr; ++r)
                acc[r] += (L == ALayout::rows ? a[r * lda + p] : a[p * lda + r]) * bv;
        }
        for (int r = 0; r < mr; ++r) {
            float* cp = c + size_t(r) * ldc;
            *cp = accumulate ? *cp + acc[r] : acc[r];
        }
    }

    // dst (k x NR) = transpose of b's rows 0 .. nr - 1 (each k long, stride ldb)
    static void pack_b(const float* b, int ldb, int k, int nr, float* dst) {
        for (int j = 0; j < nr; ++j)
            for (int p = 0; p < k; ++p) dst[p * NR + j] = b[size_t(j) * ldb + p];
    }
};

}  // namespace

void gemm_blocked_portable(const GemmArgs& g) { gemm_blocked<PortableKernel>(g); }
