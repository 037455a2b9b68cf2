// What a training episode stores, read back from the checkpoint written at its end (one
// PointMaze episode: 500 steps, c = 10, small networks):
//   - where a controller transition ends (its done flag): with --inner-dones 1 (the default) at
//     every subgoal period c and at the episode's end, with 0 only at the episode's end, the
//     reference code's default;
//   - train.csv's acting columns, recomputed from the replay: low_saturated (action components
//     within 1% of their bound) and low_step_distance (mean ||ag' - ag|| = ||g - g'||, the
//     carried subgoal's change);
//   - train.csv's high_saturated, recomputed from the episode's 50 stored subgoals (most of
//     them clipped to the bounds with --high-expl-noise 20);
//   - with --high-warmup-steps 500 those subgoals are uniform draws in the bounds (each
//     coordinate's sd near b / sqrt(3), against the untrained actor's small spread plus noise 1),
//     only the controller trains (train.csv's manager critic loss 0) and no decision counts as
//     the high level's (the timed ones of timing.csv).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <unistd.h>
#include <vector>

#include "core/tensor_file.h"
#include "rl/trainer.h"
#include "tests/check.h"
#include "tests/run_files.h"

namespace {

// one f32 entry of a checkpoint (rows x width)
std::vector<float> entry(const TensorFile& f, const std::string& name, size_t* width) {
    std::string error;
    const TensorEntry* e = f.find(name);
    CHECK(e && e->dtype == DType::f32 && e->shape.size() == 2);
    std::vector<float> v(size_t(e->shape[0] * e->shape[1]));
    CHECK(f.read_f32(name, v.data(), e->shape, &error));
    *width = size_t(e->shape[1]);
    return v;
}

// train.csv's row 1 value in the named column
double train_csv_value(const std::string& folder, const std::string& column) {
    const std::vector<std::string> cells = csv_column(read_file(folder + "/train.csv"), column);
    CHECK(!cells.empty());
    return std::stod(cells[0]);
}

// the acting columns against the replay of the episode's 500 transitions
void check_acting_columns(const TensorFile& f, const std::string& folder, const std::vector<float>& bound) {
    size_t A = 0, w = 0, w2 = 0;
    const std::vector<float> a = entry(f, "replay/low/a", &A);
    const std::vector<float> x = entry(f, "replay/low/x", &w);
    const std::vector<float> x2 = entry(f, "replay/low/x2", &w2);
    CHECK(w == w2 && w >= 2 && bound.size() == A);
    double saturated = 0, distance = 0;
    for (size_t i = 0; i < 500; ++i) {
        for (size_t j = 0; j < A; ++j) saturated += std::fabs(a[i * A + j]) >= 0.99f * bound[j];
        const double dx = double(x[i * w + w - 2]) - x2[i * w + w - 2], dy = double(x[i * w + w - 1]) - x2[i * w + w - 1];
        distance += std::sqrt(dx * dx + dy * dy);
    }
    saturated /= 500.0 * double(A);
    distance /= 500.0;
    const double csv_saturated = train_csv_value(folder, "low_saturated");
    const double csv_distance = train_csv_value(folder, "low_step_distance");
    std::printf("saturated %.4f (train.csv %.4f), step distance %.5f (train.csv %.5f)\n", saturated, csv_saturated,
                distance, csv_distance);
    CHECK(saturated > 0.0 && std::fabs(csv_saturated - saturated) < 1e-5);
    CHECK(distance > 0.0 && std::fabs(csv_distance - distance) < 1e-4 * distance);
}

// one training episode into folder with the given extra option: its checkpoint in *f, the
// shape's bounds returned
HrlShape first_episode(const char* key, const char* value, const std::string& folder, TensorFile* f) {
    TrainConfig c;
    std::string error;
    const char* options[][2] = {{"env", "PointMaze"},   {"method", "hiro"},        {"seed", "3"},
                                {"low-hidden", "16"},   {"high-hidden", "16"},     {"checkpoint-every", "500"},
                                {"log-every", "500"},   {key, value}};
    for (const auto& kv : options) CHECK(set_train_option(c, kv[0], kv[1], &error));
    c.eval_every = c.steps = int64_t(1) << 40;
    c.out = folder;
    CHECK(std::filesystem::create_directory(folder));
    Trainer t(c);
    t.start(folder);
    t.run_episode();
    CHECK(t.steps_done() == 500);
    CHECK(f->load(folder + "/checkpoint.bin", &error));
    return t.shape();
}

// the done flags of the first episode's 500 controller transitions
std::vector<float> first_episode_dones(bool inner_dones, const std::string& folder) {
    TensorFile f;
    std::string error;
    const HrlShape shape = first_episode("inner-dones", inner_dones ? "1" : "0", folder, &f);
    const TensorEntry* done = f.find("replay/low/done");
    CHECK(done && done->dtype == DType::f32 && done->shape.size() == 2 && done->shape[0] >= 500);
    std::vector<float> flags(size_t(done->shape[0]));
    CHECK(f.read_f32("replay/low/done", flags.data(), done->shape, &error));
    flags.resize(500);
    check_acting_columns(f, folder, shape.action_bound);
    return flags;
}

// train.csv's high_saturated against the episode's 50 stored subgoals (50 x G): the share of
// components within 1% of their bound
double check_high_saturated(const std::string& folder, const std::vector<float>& g, const std::vector<float>& bound) {
    const size_t G = bound.size();
    double saturated = 0;
    for (size_t i = 0; i < 50; ++i)
        for (size_t d = 0; d < G; ++d) saturated += std::fabs(g[i * G + d]) >= 0.99f * bound[d];
    saturated /= double(50 * G);
    CHECK(std::fabs(train_csv_value(folder, "high_saturated") - saturated) < 1e-5);
    return saturated;
}

// with exploration noise 20 on bounds of 10 most stored subgoals are clipped to the bounds
void check_clipped_subgoals(const std::string& folder) {
    TensorFile f;
    const std::vector<float> bound = first_episode("high-expl-noise", "20", folder, &f).subgoal_bound;
    size_t G = 0;
    const std::vector<float> g = entry(f, "replay/high/subgoal", &G);
    CHECK(G == bound.size() && g.size() >= 50 * G);
    const double saturated = check_high_saturated(folder, g, bound);
    std::printf("subgoal noise 20: %.3f of the stored subgoals' components saturated\n", saturated);
    CHECK(saturated > 0.4);
}

// the spread of the episode's 50 stored subgoals, and train.csv's manager critic loss
void check_warmup(bool warmup, const std::string& folder) {
    TensorFile f;
    const std::vector<float> bound = first_episode("high-warmup-steps", warmup ? "500" : "0", folder, &f).subgoal_bound;
    size_t G = 0;
    const std::vector<float> g = entry(f, "replay/high/subgoal", &G);
    CHECK(G == bound.size() && g.size() >= 50 * G);
    // the spread of each coordinate over the episode: a uniform draw in [-b, b] has sd b / sqrt(3)
    double spread = 0;
    for (size_t d = 0; d < G; ++d) {
        double sum = 0, sum_sq = 0;
        for (size_t i = 0; i < 50; ++i) {
            const double u = g[i * G + d] / bound[d];
            CHECK(std::fabs(u) <= 1.0);
            sum += u, sum_sq += u * u;
        }
        spread += std::sqrt(sum_sq / 50 - (sum / 50) * (sum / 50)) / double(G);
    }
    const double saturated = check_high_saturated(folder, g, bound);
    // the high level's own decisions (timed in timing.csv): none during the warm-up
    int64_t counters[13];
    std::string error;
    CHECK(f.read_i64("trainer/counters", counters, {13}, &error));
    CHECK(counters[12] == (warmup ? 0 : 50));
    const double high_loss = train_csv_value(folder, "high_critic_loss"), low_loss = train_csv_value(folder, "low_critic_loss");
    std::printf("warm-up %d: stored subgoals' sd of g_d / b_d %.3f, %.3f saturated, manager critic loss %g, "
                "controller's %g\n", int(warmup), spread, saturated, high_loss, low_loss);
    CHECK(low_loss > 0);
    if (warmup) CHECK(spread > 0.45 && spread < 0.7 && high_loss == 0);
    if (!warmup) CHECK(spread < 0.3 && high_loss > 0);
}

}  // namespace

int main() {
    char pattern[] = "/tmp/test_train_controller_data_XXXXXX";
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
    check_warmup(true, root + "/warmup");
    check_warmup(false, root + "/no_warmup");
    check_clipped_subgoals(root + "/clipped");
    std::filesystem::remove_all(root);
    std::printf("train controller data ok\n");
    return 0;
}
