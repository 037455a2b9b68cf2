// Seedable, splittable random number generator with identical streams on every machine.
//
// xoshiro256** for the bits, SplitMix64 to expand a seed, and our own deterministic log so that
// normal draws do not depend on the platform's libm. Example:
//
//   Rng rng(42);                  // a stream from a seed
//   Rng child = rng.split();      // an independent stream; rng advances by one draw
//   float u = rng.uniform();      // [0, 1)
//   float z = rng.normal();       // N(0, 1)
#pragma once
#include <cstdint>

struct RngState {
    uint64_t s[4];
    // a cached second normal from the polar method (has_spare != 0 when valid)
    double spare;
    uint32_t has_spare;
};

class Rng {
public:
    explicit Rng(uint64_t seed = 0);
    Rng(uint64_t seed, uint64_t stream);   // stream k of seed: independent of stream j != k

    uint64_t next_u64();
    uint32_t next_u32() { return uint32_t(next_u64() >> 32); }
    double uniform_double();               // [0, 1), 53 random bits
    float uniform() { return float(next_u64() >> 40) * 0x1.0p-24f; }   // [0, 1), 24 random bits
    float uniform(float lo, float hi) { return lo + (hi - lo) * uniform(); }
    double normal_double();                // N(0, 1)
    float normal() { return float(normal_double()); }
    float normal(float mean, float stddev) { return mean + stddev * normal(); }
    uint64_t below(uint64_t n);            // uniform integer in [0, n), unbiased; n > 0

    Rng split();                           // a new independent stream derived from this one

    RngState state() const;                // exact save/restore
    void set_state(const RngState& st);    // st must pass rng_state_valid

private:
    uint64_t s_[4];
    double spare_ = 0.0;
    bool has_spare_ = false;
};

// whether st can come from Rng::state(): not the all-zero stream (every draw would be 0 and
// normal() would never return), has_spare 0 or 1, a finite spare. Check states read from files.
bool rng_state_valid(const RngState& st);

// log(x) for x > 0, computed with plain IEEE arithmetic (same bits on every machine).
double det_log(double x);
