// Internal to core/gemm*.cpp: the arguments of one blocked product and the per-ISA entry points.
//
// Every form is reduced to C (m x n) [+]= A (m x k) * B (k x n) with strided operands:
// element (i, p) of A is a[i * a_rs + p * a_cs], element (p, j) of B is b[p * b_rs + j * b_cs].
//   nn: a_rs = lda, a_cs = 1;   b_rs = ldb, b_cs = 1
//   nt: a_rs = lda, a_cs = 1;   b_rs = 1,   b_cs = ldb   (B is packed into panels first)
//   tn: a_rs = 1,   a_cs = lda; b_rs = ldb, b_cs = 1
// A is always read in place (one of its strides is 1); B is read in place when b_cs == 1 and
// packed by transposition when b_rs == 1.
#pragma once

#include "core/gemm.h"

struct GemmArgs {
    int m, n, k;
    const float* a;
    int a_rs, a_cs;
    const float* b;
    int b_rs, b_cs;
    float* c;   // (m x ldc)
    int ldc;
    bool accumulate;
    float* b_pack;     // workspace for packed B panels when b_cs != 1: NR * k floats when serial,
                       // ceil(n / NR) * NR * k when threaded; 64-byte aligned
    int threads;       // OpenMP threads to use (1 = serial)
    const GemmEpilogue* epilogue;   // null: none
};

// register tile (MR rows x NR columns) of each kernel family; NR sizes the pack workspace
constexpr int kGemmMrAvx512 = 12, kGemmNrAvx512 = 32;
constexpr int kGemmMrAvx2 = 6, kGemmNrAvx2 = 16;
constexpr int kGemmMrPortable = 4, kGemmNrPortable = 16;
// byte alignment of the pack workspace: a packed panel row starts on a cache line
constexpr int kGemmPackAlign = 64;

void gemm_blocked_avx512(const GemmArgs& g);
void gemm_blocked_avx2(const GemmArgs& g);
void gemm_blocked_portable(const GemmArgs& g);
#if defined(__x86_64__) && defined(__linux__)
// core/gemm_amx.cpp: whether this CPU has AMX and Linux lets the process use it (asked once),
// and the bf16x3 product (b_pack unused)
bool gemm_amx_permitted();
void gemm_amx_bf16x3(const GemmArgs& g);
#endif
