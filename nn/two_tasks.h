// run_two_tasks: two independent pieces of work on two OpenMP threads, when the caller may use
// two (OpenMP allows more than one thread and the call is not already inside a parallel
// region), one after the other otherwise. Each task runs with the caller's floating-point mode
// (core/float_env.h: flush-to-zero), and any product it computes runs on its one thread (core/
// gemm.h splits only outside parallel regions), so a task gives the same bits wherever it runs
// and results do not depend on the thread count.
//
//   run_two_tasks([&](int task) { (task == 0 ? q1 : q2).forward(...); });
//   run_in_two_parts(n, 16, n >= 32768, [&](int begin, int count) { update(begin, count); });
//
// Coarse tasks (a whole network's pass, half of an optimiser's parameters) keep the number of
// thread wake-ups per training step small, which is what makes a second thread pay on a shared
// machine.
#pragma once

#include "core/float_env.h"

#ifdef _OPENMP
#include <omp.h>
#endif

// whether run_two_tasks would use two threads here
inline bool two_threads_available() {
#ifdef _OPENMP
    return omp_get_max_threads() >= 2 && !omp_in_parallel();
#else
    return false;
#endif
}

// task(0) and task(1), in parallel when two threads are available
template <class Task>
void run_two_tasks(Task&& task) {
#ifdef _OPENMP
    if (two_threads_available()) {
        const FloatEnv env = float_env_get();
#pragma omp parallel for num_threads(2) schedule(static, 1)
        for (int t = 0; t < 2; ++t) {
            float_env_set(env);
            task(t);
        }
        return;
    }
#endif
    task(0);
    task(1);
}

// part(begin, count) over [0, n): as two parts on two threads when worth_two and two threads
// are available (the first part's length a multiple of granule, e.g. whole vectors), else as
// part(0, n). Only for work whose every element is computed the same way however [0, n) is cut.
template <class Part>
void run_in_two_parts(int n, int granule, bool worth_two, Part&& part) {
    if (!worth_two || !two_threads_available()) {
        part(0, n);
        return;
    }
    const int first = n / 2 / granule * granule;
    run_two_tasks([&](int task) { task == 0 ? part(0, first) : part(first, n - first); });
}
