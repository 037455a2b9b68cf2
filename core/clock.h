// Monotonic wall time in seconds (steady clock; only differences mean anything), for timing
// training, benchmarks and progress.
#pragma once
#include <chrono>

inline double now_seconds() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
