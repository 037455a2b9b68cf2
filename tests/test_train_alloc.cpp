// Zero heap allocations per env step and per update once a run is warm: a whole training episode
// (500 PointMaze steps: every action, env step, subgoal decision, replay insert, the episode-end
// controller and manager updates with the HIRO correction, a GP refit for hidi, and a train.csv
// row) allocates nothing after two warm-up episodes, for hiro and hidi (small networks, so the
// test is quick; the code paths are those of the full-size run). This binary counts operator new
// (tests/alloc_counter.h).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

#include "rl/trainer.h"
#include "tests/alloc_counter.h"
#include "tests/check.h"

namespace {

void check_episode_allocates_nothing(const std::string& method, const std::string& folder) {
    TrainConfig c;
    std::string error;
    const char* options[][2] = {{"env", "PointMaze"},      {"method", method.c_str()}, {"seed", "2"},
                                {"low-hidden", "32"},      {"high-hidden", "32"},      {"diffusion-hidden", "32"},
                                {"gp-inducing", "16"},     {"gp-data", "256"},         {"gp-refit-every", "500"},
                                {"ema-start", "20"},       {"log-every", "500"}};
    for (const auto& kv : options) CHECK(set_train_option(c, kv[0], kv[1], &error));
    c.eval_every = c.checkpoint_every = c.steps = int64_t(1) << 40;
    c.out = folder;
    CHECK(std::filesystem::create_directory(folder));
    Trainer t(c);
    t.start(folder);
    t.run_episode();
    t.run_episode();
    const long before = allocation_count();
    t.run_episode();
    const long allocations = allocation_count() - before;
    std::printf("%s: %ld allocations in episode 3 (steps %lld)\n", method.c_str(), allocations,
                (long long)t.steps_done());
    CHECK(t.steps_done() == 1500);
    CHECK(allocations == 0);
    // the episode's train.csv row: for hidi, its GP refit happened (high_gp_fits, column 10)
    std::ifstream csv(folder + "/train.csv");
    std::string line, last;
    while (std::getline(csv, line)) last = line;
    CHECK(last.rfind("1500,3,", 0) == 0);
    std::istringstream cells(last);
    std::string cell;
    for (int column = 0; column < 10; ++column) CHECK(std::getline(cells, cell, ','));
    CHECK(cell == (method == "hidi" ? "1" : "0"));
}

}  // namespace

int main() {
    char tmpl[] = "/tmp/test_train_alloc_XXXXXX";
    CHECK(mkdtemp(tmpl) != nullptr);
    const std::string dir = tmpl;
    check_episode_allocates_nothing("hiro", dir + "/hiro");
    check_episode_allocates_nothing("hidi", dir + "/hidi");
    std::filesystem::remove_all(dir);
    std::printf("train alloc ok\n");
    return 0;
}
