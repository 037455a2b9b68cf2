// Microbenchmark registry for bin/bench.
//
// Each bench/*.cpp file adds its benchmarks in one add_*_benches function (declared below and
// called by bench/main.cpp). A benchmark's setup runs only when the benchmark is selected; it
// returns the work to time. Output, one line each (spec: bench.md):
//
//   NAME median_us=<float> gflops=<float or 0> reps=<int> [key=value ...]
#pragma once
#include <functional>
#include <string>
#include <vector>

struct BenchRun {
    std::function<void()> step;           // one call of the measured work
    double flops = 0.0;                   // counted multiply-adds x 2 per call, 0 if not meaningful
    std::function<std::string()> extra;   // optional extra " key=value" fields, read after timing
    std::function<void()> teardown;       // optional, runs once after timing
};

struct Benchmark {
    std::string name;
    std::function<BenchRun()> setup;      // builds inputs and returns the work to time
};

void add_core_benches(std::vector<Benchmark>& out);   // bench/bench_core.cpp: gemm_*
void add_nn_benches(std::vector<Benchmark>& out);     // bench/bench_nn.cpp: mlp_*
void add_gp_benches(std::vector<Benchmark>& out);     // bench/bench_gp.cpp: sgpr_*
void add_diffusion_benches(std::vector<Benchmark>& out);   // bench/bench_diffusion.cpp: diffusion_*
void add_env_benches(std::vector<Benchmark>& out);    // bench/bench_env.cpp: env_step_*
void add_rl_benches(std::vector<Benchmark>& out);     // bench/bench_rl.cpp: td3_update_*, hiro_correction_*
void add_train_benches(std::vector<Benchmark>& out);  // bench/bench_train.cpp: train_* (end to end)
