#include "core/rng.h"

#include <cmath>
#include <cstring>

namespace {

uint64_t splitmix64(uint64_t& x) {
    uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

void seed_state(uint64_t* s, uint64_t seed) {
    uint64_t x = seed;
    for (int i = 0; i < 4; ++i) s[i] = splitmix64(x);
    if ((s[0] | s[1] | s[2] | s[3]) == 0) s[0] = 1;   // xoshiro must not be all zero
}

}  // namespace

Rng::Rng(uint64_t seed) { seed_state(s_, seed); }

Rng::Rng(uint64_t seed, uint64_t stream) {
    // mix the stream index into the seed through one SplitMix64 round of its own
    uint64_t x = stream ^ 0x5851f42d4c957f2dULL;
    seed_state(s_, seed ^ splitmix64(x));
}

uint64_t Rng::next_u64() {
    const uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
}

double Rng::uniform_double() { return double(next_u64() >> 11) * 0x1.0p-53; }

uint64_t Rng::below(uint64_t n) {
    // Lemire's rejection on the 64x64 -> 128 product
    uint64_t x = next_u64();
    __uint128_t m = __uint128_t(x) * n;
    uint64_t low = uint64_t(m);
    if (low < n) {
        const uint64_t threshold = (0 - n) % n;
        while (low < threshold) {
            x = next_u64();
            m = __uint128_t(x) * n;
            low = uint64_t(m);
        }
    }
    return uint64_t(m >> 64);
}

double Rng::normal_double() {
    if (has_spare_) {
        has_spare_ = false;
        return spare_;
    }
    // Marsaglia's polar method: only +, *, /, sqrt (exact in IEEE) and det_log
    double u, v, q;
    do {
        u = 2.0 * uniform_double() - 1.0;
        v = 2.0 * uniform_double() - 1.0;
        q = u * u + v * v;
    } while (q >= 1.0 || q == 0.0);
    const double f = std::sqrt(-2.0 * det_log(q) / q);
    spare_ = v * f;
    has_spare_ = true;
    return u * f;
}

Rng Rng::split() {
    Rng child(0);
    uint64_t x = next_u64();
    seed_state(child.s_, splitmix64(x) ^ next_u64());
    return child;
}

RngState Rng::state() const {
    // zeroed first, so the padding is zero too when the struct is saved as bytes
    RngState st;
    std::memset(&st, 0, sizeof st);
    for (int i = 0; i < 4; ++i) st.s[i] = s_[i];
    st.spare = spare_;
    st.has_spare = has_spare_ ? 1u : 0u;
    return st;
}

bool rng_state_valid(const RngState& st) {
    const bool zero_stream = (st.s[0] | st.s[1] | st.s[2] | st.s[3]) == 0;
    return !zero_stream && st.has_spare <= 1 && std::isfinite(st.spare);
}

void Rng::set_state(const RngState& st) {
    for (int i = 0; i < 4; ++i) s_[i] = st.s[i];
    spare_ = st.spare;
    has_spare_ = st.has_spare != 0;
}

double det_log(double x) {
    // x = m * 2^e with m in [sqrt(1/2), sqrt(2)); log m = 2 atanh(r), r = (m-1)/(m+1), |r| < 0.172
    int e = 0;
    double m = std::frexp(x, &e);   // exact: m in [0.5, 1)
    if (m < 0.70710678118654752440) {
        m *= 2.0;
        e -= 1;
    }
    const double r = (m - 1.0) / (m + 1.0);
    const double r2 = r * r;
    // atanh series to r^41: error below 1e-17 relative at |r| = 0.172
    double sum = 0.0;
    for (int k = 41; k >= 3; k -= 2) sum = (sum + 1.0 / k) * r2;
    const double log_m = 2.0 * r * (1.0 + sum);
    return log_m + double(e) * 0.69314718055994530942;
}
