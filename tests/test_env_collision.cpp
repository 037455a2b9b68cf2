// Manual collision keeps the torso out of the wall cells under random actions (and the check
// does see violations when it is off); --stochastic adds x,y noise of the requested standard
// deviation, measured against a noise-free twin stepped from the same state.
#include "env/task.h"
#include "core/rng.h"
#include "tests/check.h"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace {

// the U maze at S = 4 written out by hand: start (1, 1), cell (i, j) centred at (4(j-1), 4(i-1))
const char* u_maze[5] = {"11111", "10001", "11101", "10001", "11111"};

bool inside_u_wall(double x, double y) {
    for (int i = 0; i < 5; ++i)
        for (int j = 0; j < 5; ++j)
            if (u_maze[i][j] == '1' && std::fabs(x - 4.0 * (j - 1)) <= 2 && std::fabs(y - 4.0 * (i - 1)) <= 2)
                return true;
    return false;
}

// torso positions inside a wall after a step, over random-action episodes
int wall_violations(const std::string& name, double sigma, bool manual_collision, int episodes, int steps) {
    TaskConfig c;
    c.name = name;
    c.stochastic_sigma = sigma;
    c.manual_collision = manual_collision;
    std::unique_ptr<Task> t = make_task(c);
    const TaskInfo& info = t->info();
    Rng rng(5);
    std::vector<float> a(size_t(info.action_dim));
    int violations = 0;
    for (int e = 0; e < episodes; ++e) {
        t->reset(uint64_t(e), false);
        for (int s = 0; s < steps; ++s) {
            for (int k = 0; k < info.action_dim; ++k) a[k] = rng.uniform(info.action_low[k], info.action_high[k]);
            t->step(a.data());
            violations += inside_u_wall(t->data()->qpos[0], t->data()->qpos[1]);
        }
    }
    return violations;
}

// noise of one step = x,y of the noisy task minus x,y of a noise-free twin restored to the same
// state and given the same action; returns (n x 2) samples
std::vector<double> noise_samples(const std::string& name, double sigma, bool eval, int steps) {
    TaskConfig c;
    c.name = name;
    c.stochastic_sigma = sigma;
    c.manual_collision = false;   // a revert would replace the noise
    std::unique_ptr<Task> noisy = make_task(c);
    c.stochastic_sigma = 0;
    std::unique_ptr<Task> clean = make_task(c);
    const TaskInfo& info = noisy->info();
    Rng rng(8);
    std::vector<float> a(size_t(info.action_dim));
    std::vector<double> samples;
    TaskState state;
    noisy->reset(1, eval);
    for (int s = 0; s < steps; ++s) {
        noisy->save_state(&state);
        clean->restore_state(state);
        for (int k = 0; k < info.action_dim; ++k) a[k] = rng.uniform(info.action_low[k], info.action_high[k]);
        if (noisy->step(a.data()).done) noisy->reset(uint64_t(s + 2), eval);
        else {
            clean->step(a.data());
            samples.push_back(noisy->data()->qpos[0] - clean->data()->qpos[0]);
            samples.push_back(noisy->data()->qpos[1] - clean->data()->qpos[1]);
        }
    }
    return samples;
}

void check_noise(const std::string& name, double sigma, bool eval, int steps) {
    const std::vector<double> s = noise_samples(name, sigma, eval, steps);
    const size_t n = s.size() / 2;
    double mean[2] = {0, 0}, var[2] = {0, 0}, cov = 0;
    for (size_t i = 0; i < n; ++i)
        for (int k = 0; k < 2; ++k) mean[k] += s[2 * i + k] / double(n);
    for (size_t i = 0; i < n; ++i) {
        for (int k = 0; k < 2; ++k) var[k] += (s[2 * i + k] - mean[k]) * (s[2 * i + k] - mean[k]) / double(n - 1);
        cov += (s[2 * i] - mean[0]) * (s[2 * i + 1] - mean[1]) / double(n - 1);
    }
    std::printf("%s sigma %g: n %zu, mean (%.5f, %.5f), sd (%.5f, %.5f), corr %.4f\n", name.c_str(), sigma, n, mean[0],
                mean[1], std::sqrt(var[0]), std::sqrt(var[1]), cov / std::sqrt(var[0] * var[1]));
    // the sample sd has standard error about sigma / sqrt(2n) (1.3% at n = 3000): allow 10%;
    // the mean 5 standard errors; the x-y correlation 5 / sqrt(n)
    for (int k = 0; k < 2; ++k) {
        CHECK(std::fabs(std::sqrt(var[k]) / sigma - 1) < 0.10);
        CHECK(std::fabs(mean[k]) < 5 * sigma / std::sqrt(double(n)));
    }
    CHECK(std::fabs(cov / std::sqrt(var[0] * var[1])) < 5 / std::sqrt(double(n)));
}

}  // namespace

int main() {
    // strong x,y noise pushes the agent into walls unless manual collision reverts it
    const int point_off = wall_violations("PointMaze", 0.3, false, 6, 500);
    const int point_on = wall_violations("PointMaze", 0.3, true, 6, 500);
    const int ant_on = wall_violations("AntMaze", 0.3, true, 3, 500);
    std::printf("wall violations: Point without manual collision %d, with %d; Ant with %d\n", point_off,
                point_on, ant_on);
    CHECK(point_off > 0);
    CHECK(point_on == 0 && ant_on == 0);
    // no noise, random actions: manual collision still holds
    CHECK(wall_violations("PointMaze", 0.0, true, 4, 500) == 0);

    // the noise has the requested standard deviation, in training and in evaluation
    check_noise("AntMaze", 0.05, false, 3000);
    check_noise("AntMaze", 0.05, true, 1500);
    check_noise("PointMaze", 0.2, false, 3000);
    std::printf("test_env_collision: ok\n");
    return 0;
}
