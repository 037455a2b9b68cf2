// Where a controller transition ends (its done flag in the low-level replay): with --inner-dones 1
// (the default) at every subgoal period c and at the episode's end, with 0 only at the episode's
// end, the reference code's default. One PointMaze episode (500 steps, c = 10, small networks),
// its replay read back from the checkpoint written at the episode's end.
#include <cstdio>
#include <filesystem>
#include <string>
#include <unistd.h>
#include <vector>

#include "core/tensor_file.h"
#include "rl/trainer.h"
#include "tests/check.h"

namespace {

// the done flags of the first episode's 500 controller transitions
std::vector<float> first_episode_dones(bool inner_dones, const std::string& folder) {
    TrainConfig c;
    std::string error;
    const char* options[][2] = {{"env", "PointMaze"},   {"method", "hiro"},        {"seed", "3"},
                                {"low-hidden", "16"},   {"high-hidden", "16"},     {"checkpoint-every", "500"},
                                {"inner-dones", inner_dones ? "1" : "0"}};
    for (const auto& kv : options) CHECK(set_train_option(c, kv[0], kv[1], &error));
    c.eval_every = c.steps = int64_t(1) << 40;
    c.out = folder;
    CHECK(std::filesystem::create_directory(folder));
    Trainer t(c);
    t.start(folder);
    t.run_episode();
    CHECK(t.steps_done() == 500);
    TensorFile f;
    CHECK(f.load(folder + "/checkpoint.bin", &error));
    const TensorEntry* done = f.find("replay/low/done");
    CHECK(done && done->dtype == DType::f32 && done->shape.size() == 2 && done->shape[0] >= 500);
    std::vector<float> flags(size_t(done->shape[0]));
    CHECK(f.read_f32("replay/low/done", flags.data(), done->shape, &error));
    flags.resize(500);
    return flags;
}

}  // namespace

int main() {
    char pattern[] = "/tmp/test_train_dones_XXXXXX";
    const std::string root = mkdtemp(pattern);
    const std::vector<float> inner = first_episode_dones(true, root + "/inner");
    const std::vector<float> episode = first_episode_dones(false, root + "/episode");
    int inner_count = 0, episode_count = 0;
    for (int i = 0; i < 500; ++i) {
        CHECK(inner[size_t(i)] == ((i + 1) % 10 == 0 ? 1.0f : 0.0f));
        CHECK(episode[size_t(i)] == (i == 499 ? 1.0f : 0.0f));
        inner_count += inner[size_t(i)] == 1.0f;
        episode_count += episode[size_t(i)] == 1.0f;
    }
    std::printf("done flags in one episode: %d with inner dones, %d without\n", inner_count, episode_count);
    std::filesystem::remove_all(root);
    std::printf("train dones ok\n");
    return 0;
}
