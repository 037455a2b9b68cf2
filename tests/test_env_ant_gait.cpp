// The Ant model can walk: an open-loop sine gait (found once by a random search over 1500 gaits
// of period 4-20 steps, amplitude 10-30 and random phases) carries the torso along AntMaze's
// first corridor (5.6 in 100 steps), more than ten times as far as uniformly random torques, and
// the torso stays up. A trained controller must find such a gait; the search's best moved 0.097
// per step (with manual collision off).
#include "core/rng.h"
#include "env/task.h"
#include "tests/check.h"

#include <cmath>
#include <cstdio>
#include <memory>

namespace {

const double kPeriod = 9.371, kAmplitude = 24.09;
const double kPhase[8] = {4.079, 1.312, 4.678, 6.143, 2.611, 0.575, 1.642, 1.438};

enum class Drive { gait, zero, random };

struct Walk {
    double dx, dy, min_z;
};

Walk walk(Drive drive, int steps) {
    TaskConfig config;   // AntMaze with its walls and manual collision
    std::unique_ptr<Task> task = make_task(config);
    task->reset(7, /*eval=*/false);
    const float* o = task->observation();
    const double x0 = o[0], y0 = o[1];
    Rng rng(3);
    float a[8];
    Walk w{0, 0, 1e9};
    for (int t = 0; t < steps; ++t) {
        for (int j = 0; j < 8; ++j)
            a[j] = drive == Drive::gait   ? float(kAmplitude * std::sin(2 * M_PI * t / kPeriod + kPhase[j]))
                   : drive == Drive::zero ? 0.0f
                                          : rng.uniform(-30.0f, 30.0f);
        task->step(a);
        w.min_z = std::fmin(w.min_z, o[2]);
    }
    w.dx = o[0] - x0;
    w.dy = o[1] - y0;
    return w;
}

}  // namespace

int main() {
    const Walk gait = walk(Drive::gait, 100), still = walk(Drive::zero, 100), random = walk(Drive::random, 100);
    const double d_gait = std::hypot(gait.dx, gait.dy), d_still = std::hypot(still.dx, still.dy),
                 d_random = std::hypot(random.dx, random.dy);
    std::printf("100 steps: gait %.2f (dx %.2f, dy %.2f, torso z >= %.2f), zero torques %.2f, random torques %.2f\n",
                d_gait, gait.dx, gait.dy, gait.min_z, d_still, d_random);
    CHECK(d_gait >= 4.0);
    CHECK(gait.min_z > 0.3);   // upright: the torso sphere's centre stays well above the floor
    CHECK(d_still < 0.3);
    CHECK(d_random < 2.0 && d_gait > 5 * d_random);
    return 0;
}
