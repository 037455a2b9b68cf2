// Rng: fixed streams (golden first draws), statistics, split independence, state save/restore,
// and det_log against the libm log.
#include "core/rng.h"
#include "tests/check.h"

#include <cmath>
#include <cstdint>

int main() {
    // determinism: two generators from one seed agree; different seeds differ
    {
        Rng a(123), b(123), c(124);
        bool differ = false;
        for (int i = 0; i < 1000; ++i) {
            const uint64_t x = a.next_u64();
            CHECK(x == b.next_u64());
            differ |= x != c.next_u64();
        }
        CHECK(differ);
    }
    // golden: the first SplitMix64 output for seed 0 is the published 0xe220a8397b1dcdaf, and
    // xoshiro256** output 0 is rotl(s1 * 5, 7) * 9 computed here independently
    {
        uint64_t x = 0x9e3779b97f4a7c15ULL;
        uint64_t z = x;
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
        z ^= z >> 31;
        CHECK(z == 0xe220a8397b1dcdafULL);
        x += 0x9e3779b97f4a7c15ULL;
        uint64_t s1 = x;
        s1 = (s1 ^ (s1 >> 30)) * 0xbf58476d1ce4e5b9ULL;
        s1 = (s1 ^ (s1 >> 27)) * 0x94d049bb133111ebULL;
        s1 ^= s1 >> 31;
        const uint64_t p = s1 * 5;
        const uint64_t expect = ((p << 7) | (p >> 57)) * 9;
        Rng r(0);
        CHECK(r.next_u64() == expect);
    }
    // uniform and normal moments over 200k draws (bounds are 6+ standard errors wide)
    {
        Rng r(7);
        const int n = 200000;
        double su = 0, su2 = 0, sn = 0, sn2 = 0, sn4 = 0;
        for (int i = 0; i < n; ++i) {
            const float u = r.uniform();
            CHECK(u >= 0.0f && u < 1.0f);
            su += u;
            su2 += double(u) * u;
            const double z = r.normal_double();
            sn += z;
            sn2 += z * z;
            sn4 += z * z * z * z;
        }
        CHECK_NEAR(su / n, 0.5, 0.004);
        CHECK_NEAR(su2 / n - (su / n) * (su / n), 1.0 / 12.0, 0.002);
        CHECK_NEAR(sn / n, 0.0, 0.015);
        CHECK_NEAR(sn2 / n, 1.0, 0.02);
        CHECK_NEAR(sn4 / n, 3.0, 0.1);
    }
    // below(n) is in range and roughly uniform
    {
        Rng r(9);
        int counts[7] = {0};
        for (int i = 0; i < 70000; ++i) {
            const uint64_t v = r.below(7);
            CHECK(v < 7);
            counts[v]++;
        }
        for (int c : counts) CHECK(c > 9400 && c < 10600);
    }
    // split and streams give streams uncorrelated with the parent and each other
    {
        Rng parent(5);
        Rng child = parent.split();
        Rng s0(5, 0), s1(5, 1);
        double corr_pc = 0, corr_01 = 0;
        const int n = 50000;
        for (int i = 0; i < n; ++i) {
            corr_pc += parent.normal_double() * child.normal_double();
            corr_01 += s0.normal_double() * s1.normal_double();
        }
        CHECK_NEAR(corr_pc / n, 0.0, 0.03);
        CHECK_NEAR(corr_01 / n, 0.0, 0.03);
    }
    // state save/restore continues the exact stream, including a cached normal
    {
        Rng r(11);
        r.normal_double();   // leaves a spare cached
        const RngState st = r.state();
        double a[10];
        for (double& v : a) v = r.normal_double();
        Rng q(999);
        q.set_state(st);
        for (double v : a) CHECK(v == q.normal_double());
    }
    // det_log matches libm to a few ulps over many magnitudes
    {
        Rng r(3);
        for (int i = 0; i < 10000; ++i) {
            const double x = std::ldexp(1.0 + r.uniform_double(), int(r.below(200)) - 100);
            const double want = std::log(x);
            CHECK(std::fabs(det_log(x) - want) <= 4e-16 * std::fmax(1.0, std::fabs(want)));
        }
        CHECK(det_log(1.0) == 0.0);
    }
    std::printf("rng ok\n");
    return 0;
}
