// End-to-end training benchmarks for bin/bench (spec bench.md): hiro and hidi on Ant Maze (U)
// with the default configuration (full-size networks, the spec's schedule), as bin/train runs
// them but without evaluations or checkpoints. Setup trains two episodes (1000 env steps, as the
// PyTorch peer's warm-up); each timed call is one more episode of 500 env steps with all its
// updates (the GP refits every 1000 steps fall in every other episode). steps_per_s is over every
// episode after the warm-up, so refits count at their rate. The _t2 variants run 2 OpenMP threads
// whatever --threads says.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include "bench/bench.h"
#include "core/clock.h"
#include "rl/trainer.h"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace {

struct TrainBench {
    std::string folder;
    std::unique_ptr<Trainer> trainer;
    int64_t first_step = 0;   // env steps when the timed episodes began
    double seconds = 0;       // their wall time
    int threads_before = 1;
};

BenchRun train_antmaze(const std::string& method, int threads) {
    auto b = std::make_shared<TrainBench>();
#ifdef _OPENMP
    b->threads_before = omp_get_max_threads();
    if (threads > 0) omp_set_num_threads(threads);
#endif
    TrainConfig config;
    std::string error;
    if (!set_train_option(config, "env", "AntMaze", &error) || !set_train_option(config, "method", method, &error))
        throw std::runtime_error(error);
    config.eval_every = config.checkpoint_every = config.log_every = config.steps = int64_t(1) << 40;
    char tmpl[] = "/tmp/bench_train_XXXXXX";
    if (!mkdtemp(tmpl)) throw std::runtime_error("bench: cannot create a folder under /tmp");
    b->folder = tmpl;
    config.out = b->folder;
    b->trainer = std::make_unique<Trainer>(config);
    b->trainer->start(b->folder);
    while (b->trainer->steps_done() < 1000) b->trainer->run_episode();
    b->first_step = b->trainer->steps_done();

    BenchRun run;
    run.step = [b]() {
        const double t0 = now_seconds();
        b->trainer->run_episode();
        b->seconds += now_seconds() - t0;
    };
    run.extra = [b]() {
        char buf[96];
        const double steps = double(b->trainer->steps_done() - b->first_step);
        std::snprintf(buf, sizeof buf, " steps_per_s=%.1f env_steps=%.0f", steps / b->seconds, steps);
        return std::string(buf);
    };
    run.teardown = [b]() {
        b->trainer.reset();
        std::error_code ignored;
        std::filesystem::remove_all(b->folder, ignored);
#ifdef _OPENMP
        omp_set_num_threads(b->threads_before);
#endif
    };
    return run;
}

}  // namespace

void add_train_benches(std::vector<Benchmark>& out) {
    out.push_back({"train_hiro_antmaze", [] { return train_antmaze("hiro", 0); }});
    out.push_back({"train_hidi_antmaze", [] { return train_antmaze("hidi", 0); }});
    out.push_back({"train_hiro_antmaze_t2", [] { return train_antmaze("hiro", 2); }});
    out.push_back({"train_hidi_antmaze_t2", [] { return train_antmaze("hidi", 2); }});
}
