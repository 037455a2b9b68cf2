// bin/bench: runs the microbenchmarks of spec bench.md, one line each.
//   bin/bench [--threads N] [--kernel FAMILY] [--min-seconds S] [--list] [NAME ...]
// NAME may be an exact benchmark name or a prefix ending in '*' (e.g. 'gemm_*').
#include "bench/bench.h"
#include "core/clock.h"
#include "core/float_env.h"
#include "core/gemm.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace {

bool selected(const std::string& name, const std::vector<std::string>& patterns) {
    if (patterns.empty()) return true;
    for (const std::string& p : patterns) {
        if (!p.empty() && p.back() == '*') {
            if (name.compare(0, p.size() - 1, p, 0, p.size() - 1) == 0) return true;
        } else if (name == p) {
            return true;
        }
    }
    return false;
}

void usage(FILE* f) {
    std::fprintf(f,
                 "usage: bench [--threads N] [--kernel FAMILY] [--min-seconds S] [--list] [NAME ...]\n"
                 "  NAME          a benchmark name, or a prefix ending in '*'; default: all\n"
                 "  --threads N   OpenMP threads (default 1)\n"
                 "  --kernel FAMILY  the GEMM kernel family for every benchmark: avx512, avx2,\n"
                 "                portable or amx_bf16x3 (default: the fastest float32 one here)\n"
                 "  --min-seconds S  time spent timing each benchmark (default 0.5)\n"
                 "  --list        print the benchmark names and exit\n");
}

}  // namespace

int main(int argc, char** argv) {
    int threads = 1;
    double min_seconds = 0.5;
    bool list = false;
    std::vector<std::string> patterns;
    for (int i = 1; i < argc; ++i) {
        const char* a = argv[i];
        if (!std::strcmp(a, "--help") || !std::strcmp(a, "-h")) {
            usage(stdout);
            return 0;
        } else if (!std::strcmp(a, "--threads") && i + 1 < argc) {
            char* end = nullptr;
            threads = int(std::strtol(argv[++i], &end, 10));
            if (*end || threads < 1 || threads > 256) {
                std::fprintf(stderr, "bench: --threads wants an integer in 1..256, got '%s'\n", argv[i]);
                return 2;
            }
        } else if (!std::strcmp(a, "--min-seconds") && i + 1 < argc) {
            char* end = nullptr;
            min_seconds = std::strtod(argv[++i], &end);
            if (*end || !(min_seconds > 0 && min_seconds < 3600)) {
                std::fprintf(stderr, "bench: --min-seconds wants a number in (0, 3600), got '%s'\n", argv[i]);
                return 2;
            }
        } else if (!std::strcmp(a, "--kernel") && i + 1 < argc) {
            if (!gemm_force_kernel(argv[++i])) {
                std::fprintf(stderr, "bench: --kernel '%s' is not a kernel family this machine runs\n", argv[i]);
                return 2;
            }
        } else if (!std::strcmp(a, "--list")) {
            list = true;
        } else if (a[0] == '-') {
            std::fprintf(stderr, "bench: unknown option '%s'\n", a);
            usage(stderr);
            return 2;
        } else {
            patterns.push_back(a);
        }
    }
#ifdef _OPENMP
    omp_set_num_threads(threads);
#endif
    // as training runs (rl/trainer.h): subnormals flushed to zero
    set_flush_denormals(true);

    std::vector<Benchmark> all;
    add_core_benches(all);
    add_nn_benches(all);
    add_gp_benches(all);
    add_diffusion_benches(all);
    add_env_benches(all);
    add_rl_benches(all);
    add_train_benches(all);

    for (const std::string& p : patterns) {
        bool any = false;
        for (const Benchmark& b : all) any |= selected(b.name, {p});
        if (!any) {
            std::fprintf(stderr, "bench: no benchmark matches '%s' (see bench --list)\n", p.c_str());
            return 2;
        }
    }
    for (const Benchmark& b : all) {
        if (!selected(b.name, patterns)) continue;
        if (list) {
            std::printf("%s\n", b.name.c_str());
            continue;
        }
        BenchRun run = b.setup();
        // warm-up: at least one call and 10% of the timing budget
        const double warm_end = now_seconds() + 0.1 * min_seconds;
        do run.step(); while (now_seconds() < warm_end);
        // timed calls, each measured alone, until the budget is spent (at least 5)
        std::vector<double> us;
        const double end = now_seconds() + min_seconds;
        while (us.size() < 5 || (now_seconds() < end && us.size() < 1000000)) {
            const double t0 = now_seconds();
            run.step();
            us.push_back((now_seconds() - t0) * 1e6);
        }
        std::sort(us.begin(), us.end());
        const double median = us[us.size() / 2];
        const double gflops = run.flops > 0 ? run.flops / (median * 1e3) : 0.0;
        std::string extra = run.extra ? run.extra() : std::string();
        if (run.teardown) run.teardown();
        std::printf("%s median_us=%.2f gflops=%.2f reps=%zu%s\n", b.name.c_str(), median, gflops,
                    us.size(), extra.c_str());
        std::fflush(stdout);
    }
    return 0;
}
