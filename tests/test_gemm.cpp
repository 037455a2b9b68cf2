// Fast GEMM kernels (every family this CPU has) against the reference loops, on awkward shapes,
// with padded leading dimensions and accumulation. Within a family every element must come out
// with the same bits however the product is cut: a block of rows and columns computed alone
// (m = 1, 2, 13 or 128, any n, any offset, padded or not) equals the same block of the whole
// product, 1 and 2 threads agree, and so do the nn, nt and tn forms of one product. The
// epilogues (bias, ReLU, gate, scale) give the bits of the plain product followed by the
// elementwise pass.
#include "core/gemm.h"
#include "core/rng.h"
#include "tests/check.h"

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace {

using GemmFn = void (*)(int, int, int, const float*, int, const float*, int, float*, int, bool);

struct Form {
    const char* name;
    GemmFn fast, ref;
    bool a_transposed, b_transposed;
};

const Form kForms[] = {
    {"nn", gemm_nn, gemm_nn_ref, false, false},
    {"nt", gemm_nt, gemm_nt_ref, false, true},
    {"tn", gemm_tn, gemm_tn_ref, true, false},
};

void fill(std::vector<float>& v, Rng& rng) {
    for (float& x : v) x = rng.uniform(-1.0f, 1.0f);
}

// one product of the given form and shape, fast vs reference; returns the fast result
std::vector<float> check_one(const Form& f, int m, int n, int k, bool accumulate, int pad, Rng& rng) {
    // stored shapes: A is (m x k) or (k x m), B is (k x n) or (n x k); C is (m x n)
    const int a_rows = f.a_transposed ? k : m, a_cols = f.a_transposed ? m : k;
    const int b_rows = f.b_transposed ? n : k, b_cols = f.b_transposed ? k : n;
    const int lda = a_cols + pad, ldb = b_cols + pad, ldc = n + pad;
    std::vector<float> A(size_t(a_rows) * lda + 1), B(size_t(b_rows) * ldb + 1), C0(size_t(m) * ldc + 1);
    fill(A, rng);
    fill(B, rng);
    fill(C0, rng);
    std::vector<float> c_fast = C0, c_ref = C0;
    f.fast(m, n, k, A.data(), lda, B.data(), ldb, c_fast.data(), ldc, accumulate);
    f.ref(m, n, k, A.data(), lda, B.data(), ldb, c_ref.data(), ldc, accumulate);
    // float rounding differs only in summation order: bound by k * eps * sum |a b| (+ |c|); the
    // bf16x3 family also drops up to 3 * 2^-16 of each |a b| (sum |a b| <= k here)
    const bool bf16x3 = std::strcmp(gemm_kernel_name(), "amx_bf16x3") == 0;
    const double tol = 4.0 * (k + 2) * 1.2e-7 * (k + 1.0) + (bf16x3 ? 3.0 * std::ldexp(1.0, -16) * k : 0.0);
    for (int i = 0; i < m; ++i) {
        for (int j = 0; j < n; ++j) CHECK_NEAR(c_fast[size_t(i) * ldc + j], c_ref[size_t(i) * ldc + j], tol);
        // padding columns and the guard element are untouched
        for (int j = n; j < ldc; ++j) CHECK(c_fast[size_t(i) * ldc + j] == C0[size_t(i) * ldc + j]);
    }
    CHECK(c_fast.back() == C0.back());
    return c_fast;
}

// the operands of one product in logical form, row-major without padding:
// A (m x k), B (k x n), C0 (m x n) the initial C
struct Problem {
    int m, n, k;
    std::vector<float> a, b, c0;
};

Problem make_problem(int m, int n, int k, Rng& rng) {
    Problem p{m, n, k, std::vector<float>(size_t(m) * k), std::vector<float>(size_t(k) * n),
              std::vector<float>(size_t(m) * n)};
    fill(p.a, rng);
    fill(p.b, rng);
    fill(p.c0, rng);
    // exact zeros of both signs, so a path that changed the sign of a zero sum would show
    for (size_t i = 0; i < p.a.size(); i += 11) p.a[i] = i % 2 ? -0.0f : 0.0f;
    return p;
}

// rows [i0, i0 + m) x columns [j0, j0 + n) of the product, computed alone by the fast kernel with
// the operands stored in the form's layout with `pad` extra floats per stored row; returns the
// block (m x n) without padding
std::vector<float> run_block(const Form& f, const Problem& p, int i0, int m, int j0, int n,
                             int pad, bool accumulate) {
    const int k = p.k;
    // stored A: (m x k) or its transpose (k x m); stored B: (k x n) or its transpose (n x k)
    const int a_rows = f.a_transposed ? k : m, a_cols = f.a_transposed ? m : k;
    const int b_rows = f.b_transposed ? n : k, b_cols = f.b_transposed ? k : n;
    const int lda = a_cols + pad, ldb = b_cols + pad, ldc = n + pad;
    std::vector<float> A(size_t(a_rows) * lda, 7.0f), B(size_t(b_rows) * ldb, 7.0f),
        C(size_t(m) * ldc, 7.0f);
    for (int i = 0; i < m; ++i)
        for (int q = 0; q < k; ++q) {
            const float v = p.a[size_t(i0 + i) * k + q];
            if (f.a_transposed) A[size_t(q) * lda + i] = v;
            else A[size_t(i) * lda + q] = v;
        }
    for (int q = 0; q < k; ++q)
        for (int j = 0; j < n; ++j) {
            const float v = p.b[size_t(q) * p.n + j0 + j];
            if (f.b_transposed) B[size_t(j) * ldb + q] = v;
            else B[size_t(q) * ldb + j] = v;
        }
    for (int i = 0; i < m; ++i)
        for (int j = 0; j < n; ++j) C[size_t(i) * ldc + j] = p.c0[size_t(i0 + i) * p.n + j0 + j];
    f.fast(m, n, k, A.data(), lda, B.data(), ldb, C.data(), ldc, accumulate);
    std::vector<float> out(size_t(m) * n);
    for (int i = 0; i < m; ++i) {
        for (int j = 0; j < n; ++j) out[size_t(i) * n + j] = C[size_t(i) * ldc + j];
        for (int j = n; j < ldc; ++j) CHECK(C[size_t(i) * ldc + j] == 7.0f);   // padding untouched
    }
    return out;
}

// the three forms of one product (A and B stored as they need) give the same bits
void check_forms_agree(int m, int n, int k, Rng& rng) {
    const Problem p = make_problem(m, n, k, rng);
    for (const bool accumulate : {false, true}) {
        const std::vector<float> nn = run_block(kForms[0], p, 0, m, 0, n, 1, accumulate);
        for (const Form& f : kForms)
            CHECK(std::memcmp(run_block(f, p, 0, m, 0, n, 1, accumulate).data(), nn.data(),
                              nn.size() * sizeof(float)) == 0);
    }
}

// every block equals the same block of the whole product, bit for bit, computed by the family
// that runs the block's shape (under amx_bf16x3 the small blocks run avx512); returns the blocks
// checked
int check_blocks(const Form& f, int k, Rng& rng) {
    const int full_m = 128, full_n = 300;
    const Problem p = make_problem(full_m, full_n, k, rng);
    const std::string family = gemm_kernel_name();
    int blocks = 0;
    for (const bool accumulate : {false, true}) {
        const std::vector<float> whole = run_block(f, p, 0, full_m, 0, full_n, 0, accumulate);
        std::vector<float> whole_by_other;   // by the other family small blocks run, if any
        for (const int m : {1, 2, 13, 64, 100, 128})
            for (const int n : {1, 8, 17, 33, 64, 77, 300}) {
                const char* block_family = gemm_kernel_name_for(m, n, k);
                const bool other = family != block_family;
                if (other && whole_by_other.empty()) {
                    CHECK(gemm_force_kernel(block_family));
                    whole_by_other = run_block(f, p, 0, full_m, 0, full_n, 0, accumulate);
                    CHECK(gemm_force_kernel(family.c_str()));
                }
                const std::vector<float>& reference = other ? whole_by_other : whole;
                // a block at the origin and one away from it (unless it is the whole product), each
                // with and without padding
                const int offsets[2][2] = {{0, 0}, {(full_m - m) * 5 / 7, (full_n - n) * 3 / 4}};
                const int placements = m == full_m && n == full_n ? 1 : 2;
                for (int o = 0; o < placements; ++o)
                    for (const int pad : {0, 3}) {
                        const int i0 = offsets[o][0], j0 = offsets[o][1];
                        const std::vector<float> block = run_block(f, p, i0, m, j0, n, pad, accumulate);
                        for (int i = 0; i < m; ++i)
                            CHECK(std::memcmp(&block[size_t(i) * n], &reference[size_t(i0 + i) * full_n + j0],
                                              size_t(n) * sizeof(float)) == 0);
                        ++blocks;
                    }
            }
    }
    return blocks;
}

using GemmEpilogueFn = void (*)(int, int, int, const float*, int, const float*, int, float*, int,
                                bool, const GemmEpilogue&);

GemmEpilogueFn with_epilogue(const Form& f) {
    if (f.fast == static_cast<GemmFn>(gemm_nn)) return gemm_nn;
    if (f.fast == static_cast<GemmFn>(gemm_nt)) return gemm_nt;
    return gemm_tn;
}

// the epilogues against the plain product of the same family followed by the elementwise
// passes, bit for bit: row bias + ReLU, column bias, gate and scale (written and accumulated);
// padding columns untouched. Returns the cases checked.
int check_epilogues(const Form& f, int m, int n, int k, Rng& rng) {
    const int a_rows = f.a_transposed ? k : m, a_cols = f.a_transposed ? m : k;
    const int b_rows = f.b_transposed ? n : k, b_cols = f.b_transposed ? k : n;
    const int pad = 2, lda = a_cols + pad, ldb = b_cols + pad, ldc = n + pad, ldg = n + 1;
    std::vector<float> A(size_t(a_rows) * lda + 1), B(size_t(b_rows) * ldb + 1), C0(size_t(m) * ldc);
    std::vector<float> row_bias(static_cast<size_t>(m)), col_bias(static_cast<size_t>(n));
    std::vector<float> gate(size_t(m) * ldg);
    fill(A, rng);
    fill(B, rng);
    fill(C0, rng);
    fill(row_bias, rng);
    fill(col_bias, rng);
    fill(gate, rng);
    const GemmEpilogueFn fast = with_epilogue(f);
    int cases = 0;
    auto same = [&](const std::vector<float>& got, const std::vector<float>& want) {
        CHECK(std::memcmp(got.data(), want.data(), got.size() * sizeof(float)) == 0);
        for (int i = 0; i < m; ++i)
            for (int j = n; j < ldc; ++j) CHECK(got[size_t(i) * ldc + j] == C0[size_t(i) * ldc + j]);
        ++cases;
    };
    // bias (per row, with ReLU; per column, without): C preset to the bias, accumulated into
    for (const bool per_row : {true, false}) {
        std::vector<float> want = C0, got = C0;
        for (int i = 0; i < m; ++i)
            for (int j = 0; j < n; ++j)
                want[size_t(i) * ldc + j] = per_row ? row_bias[size_t(i)] : col_bias[size_t(j)];
        f.fast(m, n, k, A.data(), lda, B.data(), ldb, want.data(), ldc, true);
        if (per_row)
            for (int i = 0; i < m; ++i)
                for (int j = 0; j < n; ++j) {
                    float& v = want[size_t(i) * ldc + j];
                    v = v > 0.0f ? v : 0.0f;
                }
        GemmEpilogue e;
        if (per_row) e.row_bias = row_bias.data(), e.relu = true;
        else e.col_bias = col_bias.data();
        fast(m, n, k, A.data(), lda, B.data(), ldb, got.data(), ldc, false, e);
        same(got, want);
    }
    // gate and scale (by the same array), written and accumulated
    for (const bool scale : {false, true})
        for (const bool accumulate : {false, true}) {
            std::vector<float> want = C0, got = C0;
            f.fast(m, n, k, A.data(), lda, B.data(), ldb, want.data(), ldc, accumulate);
            for (int i = 0; i < m; ++i)
                for (int j = 0; j < n; ++j) {
                    float& v = want[size_t(i) * ldc + j];
                    const float g = gate[size_t(i) * ldg + j];
                    v = scale ? v * g : g > 0.0f ? v : 0.0f;
                }
            GemmEpilogue e;
            (scale ? e.scale : e.gate) = gate.data();
            (scale ? e.ld_scale : e.ld_gate) = ldg;
            fast(m, n, k, A.data(), lda, B.data(), ldb, got.data(), ldc, accumulate, e);
            same(got, want);
        }
    return cases;
}

}  // namespace

int main() {
    const int sizes[] = {1, 2, 7, 15, 16, 17, 33, 64, 300};
    const char* kernels[] = {"portable", "avx2", "avx512", "amx_bf16x3"};
    for (const char* kernel : kernels) {
        if (!gemm_force_kernel(kernel)) {
            std::printf("kernel %s: not supported on this CPU, skipped\n", kernel);
            continue;
        }
        CHECK(std::strcmp(gemm_kernel_name(), kernel) == 0);
        // the family each shape runs: the forced one, but amx_bf16x3 leaves the small ones to avx512
        const bool amx = std::strcmp(kernel, "amx_bf16x3") == 0;
        const int shapes[][3] = {{1, 300, 300}, {300, 1, 300}, {8, 128, 300}, {300, 63, 300},
                                 {300, 128, 23}, {64, 64, 24}, {128, 300, 300}};
        for (const auto& s : shapes) {
            const bool small = s[0] < 64 || s[1] < 64 || s[2] < 24;
            CHECK(std::strcmp(gemm_kernel_name_for(s[0], s[1], s[2]), amx && small ? "avx512" : kernel) == 0);
        }
        Rng rng(1);
        int cases = 0;
        for (const Form& f : kForms)
            for (int m : sizes)
                for (int n : sizes)
                    for (int k : {1, 7, 33, 300}) {
                        // all combinations for small m, n; a sample for large ones to stay fast
                        if (m * n > 2000 && (m + n + k) % 3 != 0) continue;
                        const bool accumulate = (m + n + k) % 2 == 0;
                        check_one(f, m, n, k, accumulate, (m * 7 + n) % 3, rng);
                        ++cases;
                    }
        // the benchmark shapes, and a long k that spans several k blocks
        for (const Form& f : kForms) {
            check_one(f, 128, 300, 300, false, 0, rng);
            check_one(f, 128, 300, 300, true, 0, rng);
            check_one(f, 37, 45, 1000, true, 1, rng);
            check_one(f, 1280, 300, 40, false, 0, rng);
            cases += 4;
        }
        // k = 0 zeroes C (or leaves it when accumulating)
        {
            std::vector<float> c(6, 5.0f);
            gemm_nn(2, 3, 0, nullptr, 1, nullptr, 3, c.data(), 3, false);
            for (float x : c) CHECK(x == 0.0f);
            c.assign(6, 5.0f);
            gemm_nt(2, 3, 0, nullptr, 1, nullptr, 1, c.data(), 3, true);
            for (float x : c) CHECK(x == 5.0f);
        }
        // epilogues: one column (the gemv path), edges, k = 0, several k blocks
        int epilogue_cases = 0;
        for (const Form& f : kForms)
            for (const int m : {1, 13, 128, 300})
                for (const int n : {1, 17, 128, 300})
                    for (const int k : {0, 1, 40, 700}) {
                        if (m * n * k > 1000000 && (m + n + k) % 3 != 0) continue;
                        epilogue_cases += check_epilogues(f, m, n, k, rng);
                    }
        cases += epilogue_cases;
        // nn, nt and tn of the same operands agree
        check_forms_agree(37, 45, 300, rng);
        check_forms_agree(128, 300, 40, rng);
        // the same element has the same bits however the product is cut (k = 700: three k blocks)
        int blocks = 0;
        for (const Form& f : kForms)
            for (int k : {1, 5, 16, 300, 700}) blocks += check_blocks(f, k, rng);
#ifdef _OPENMP
        // same bits with 1 and 2 threads, on shapes large enough to be split: by column panels,
        // and (64 x 32 x 300, one panel) by rows; 300 x 128 x 40 is a first layer's forward
        const int split_shapes[][3] = {{128, 300, 300}, {300, 300, 300}, {1280, 300, 300}, {300, 128, 40}, {64, 32, 300}};
        for (const Form& f : kForms)
            for (const auto& mnk : split_shapes) {
                Rng r1(42), r2(42);
                omp_set_num_threads(1);
                const std::vector<float> one = check_one(f, mnk[0], mnk[1], mnk[2], true, 0, r1);
                omp_set_num_threads(2);
                const std::vector<float> two = check_one(f, mnk[0], mnk[1], mnk[2], true, 0, r2);
                CHECK(std::memcmp(one.data(), two.data(), one.size() * sizeof(float)) == 0);
                ++cases;
            }
        omp_set_num_threads(1);
#endif
        std::printf("kernel %s: %d cases match the reference, %d blocks match the whole product\n",
                    kernel, cases, blocks);
    }
    return 0;
}
