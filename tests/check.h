// Plain-assert helpers for the test binaries: a failed check prints where and why, then exits 1.
// Unlike assert(), these are never compiled out.
#pragma once
#include <cmath>
#include <cstdio>
#include <cstdlib>

#define CHECK(cond)                                                                   \
    do {                                                                              \
        if (!(cond)) {                                                                \
            std::fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
            std::exit(1);                                                             \
        }                                                                             \
    } while (0)

// |a - b| <= tol
#define CHECK_NEAR(a, b, tol)                                                             \
    do {                                                                                  \
        const double check_a_ = (a), check_b_ = (b), check_t_ = (tol);                   \
        if (!(std::fabs(check_a_ - check_b_) <= check_t_)) {                             \
            std::fprintf(stderr, "%s:%d: CHECK_NEAR failed: %s = %.9g, %s = %.9g, tol %.3g\n", \
                         __FILE__, __LINE__, #a, check_a_, #b, check_b_, check_t_);      \
            std::exit(1);                                                                 \
        }                                                                                 \
    } while (0)
