// The floating-point environment of the calling thread: flush-to-zero / denormals-are-zero.
//
// Training drives many weights and Adam moments towards zero (weight decay, dead ReLU units);
// once they are subnormal, every product with them is 10-100x slower on x86. Runs therefore
// flush subnormals to zero. The mode is per thread: GEMM copies the caller's mode into its
// OpenMP workers, so results stay the same for every thread count.
//
//   set_flush_denormals(true);            // at program start, before any thread is created
//   const FloatEnv env = float_env_get(); // in a worker: float_env_set(env)
#pragma once
#include <cstdint>

using FloatEnv = uint32_t;   // x86 MXCSR; 0 where there is nothing to carry

FloatEnv float_env_get();
void float_env_set(FloatEnv env);

// on: results below the smallest normal float become zero (inputs and outputs)
void set_flush_denormals(bool on);
