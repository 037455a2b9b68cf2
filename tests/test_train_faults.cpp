// Numeric faults stop a run at once and keep its last good checkpoint. A short PointMaze hiro run
// (small networks) checkpoints at its first episode end; then a NaN is put into
//   (1) the last bias of the controller's Q2: the next updates' critic loss is NaN;
//   (2) a first-layer weight of its Q1, which no loss shows (the ReLU maps NaN to 0): the next
//       checkpoint is refused by its finite-value scan, naming the entry;
//   (3) one weight of the controller's actor: its next action is NaN;
// each time Trainer::run throws a NumericFault naming what went wrong, the step and the episode,
// the checkpoint on disk is byte for byte the one before the fault, and a new trainer resumes
// from it and finishes with the eval.csv rows of a run never poisoned. A checkpoint file holding
// a NaN (rewritten with a valid checksum) is refused on resume, naming the entry.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <sys/stat.h>
#include <unistd.h>

#include "core/tensor_file.h"
#include "rl/numeric_fault.h"
#include "rl/trainer.h"
#include "tests/check.h"
#include "tests/run_files.h"

namespace {

constexpr int64_t kSteps = 1500;   // three PointMaze episodes of 500 steps

TrainConfig small_config(const std::string& folder) {
    TrainConfig c;
    std::string error;
    const char* options[][2] = {{"env", "PointMaze"},  {"method", "hiro"},        {"seed", "11"},
                                {"low-hidden", "32"},  {"high-hidden", "32"},     {"eval-every", "500"},
                                {"eval-episodes", "1"}, {"checkpoint-every", "500"}, {"log-every", "500"}};
    for (const auto& kv : options) CHECK(set_train_option(c, kv[0], kv[1], &error));
    c.steps = kSteps;
    c.out = folder;
    return c;
}

// eval.csv without the wall_seconds column
std::string eval_rows(const std::string& folder) {
    return without_last_columns(read_file(folder + "/eval.csv"), 1);
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// an uninterrupted run in folder; returns its eval rows
std::string clean_run(const std::string& folder) {
    CHECK(::mkdir(folder.c_str(), 0755) == 0);
    Trainer t(small_config(folder));
    t.start(folder);
    t.run(nullptr);
    return eval_rows(folder);
}

// a run in folder whose state poison() spoils after the first episode (and its checkpoint): the
// fault's message, which must name `expected`; then checks the checkpoint is intact and a resumed
// run ends with the clean run's eval rows
void poisoned_run(const std::string& folder, const std::function<void(Trainer&)>& poison,
                  const std::string& expected, const std::string& clean_eval) {
    // the poison goes in after episode 1: the fault comes in episode 2 (by its end at the latest)
    std::string checkpoint_before, message;
    CHECK(::mkdir(folder.c_str(), 0755) == 0);
    {
        Trainer t(small_config(folder));
        t.start(folder);
        bool poisoned = false;
        try {
            t.run([&](const TrainProgress& p) {
                if (poisoned) return;
                CHECK(p.step == 500);
                checkpoint_before = read_file(folder + "/checkpoint.bin");
                CHECK(!checkpoint_before.empty());
                poison(t);
                poisoned = true;
            });
        } catch (const NumericFault& fault) {
            message = fault.what();
        }
        CHECK(poisoned);
    }
    std::printf("fault: %s\n", message.c_str());
    CHECK(contains(message, expected) && contains(message, "(episode 2)"));
    CHECK(read_file(folder + "/checkpoint.bin") == checkpoint_before);
    CHECK(::access((folder + "/checkpoint.bin.tmp").c_str(), F_OK) != 0);
    Trainer resumed(small_config(folder));
    resumed.resume(folder);
    CHECK(resumed.steps_done() == 500);
    resumed.run(nullptr);
    CHECK(eval_rows(folder) == clean_eval);
}

}  // namespace

int main() {
    char tmpl[] = "/tmp/test_train_faults_XXXXXX";
    CHECK(mkdtemp(tmpl) != nullptr);
    const std::string dir = tmpl;
    const float nan = std::numeric_limits<float>::quiet_NaN();

    const std::string clean = clean_run(dir + "/clean");
    CHECK(std::count(clean.begin(), clean.end(), '\n') == 4);   // header + 3 evaluations

    // the last bias of Q2: its Huber loss is NaN
    poisoned_run(dir + "/critic",
                 [&](Trainer& t) {
                     ParamStore& p = t.controller().td3().critic().params();
                     p.values()[p.size() - 1] = nan;
                 },
                 "the controller's critic loss became NaN in the updates at step 1000", clean);
    // a first-layer weight of Q1: the ReLU after it turns NaN pre-activations into 0, so no loss
    // shows it, and the weight stays NaN; the checkpoint scan stops the run
    poisoned_run(dir + "/hidden", [&](Trainer& t) { t.controller().td3().critic().params().values()[7] = nan; },
                 "checkpoint entry 'low/critic/q1/layer0/W' holds a non-finite value (element 7); it was not written "
                 "at step 1000 (episode 2)",
                 clean);
    // the last bias of the actor: its tanh output, the action, is NaN
    poisoned_run(dir + "/actor",
                 [&](Trainer& t) {
                     ParamStore& p = t.controller().td3().actor_params();
                     p.values()[p.size() - 1] = nan;
                 },
                 "the controller chose a non-finite action", clean);
    // a checkpoint holding a NaN (with a valid checksum) is refused, naming the entry
    {
        const std::string folder = dir + "/critic", path = folder + "/checkpoint.bin";
        TensorFile f;
        std::string error;
        CHECK(f.load(path, &error));
        TensorFileWriter w;
        bool spoiled = false;
        std::string spoiled_name;
        for (const TensorEntry& e : f.entries()) {
            const size_t n = e.bytes.size() / 8;
            if (e.dtype == DType::f32) {
                std::vector<float> v(e.bytes.size() / 4);
                std::memcpy(v.data(), e.bytes.data(), e.bytes.size());
                if (!spoiled && e.name.rfind("low/actor/", 0) == 0 && !v.empty()) {
                    spoiled_name = e.name;
                    v.back() = std::numeric_limits<float>::infinity();
                    spoiled = true;
                }
                w.add_f32(e.name, v.data(), e.shape);
            } else if (e.dtype == DType::f64 || e.dtype == DType::i64) {
                std::vector<int64_t> v(n);
                std::memcpy(v.data(), e.bytes.data(), n * 8);
                if (e.dtype == DType::i64)
                    w.add_i64(e.name, v.data(), e.shape);
                else
                    w.add_f64(e.name, reinterpret_cast<const double*>(v.data()), e.shape);
            } else {
                w.add_bytes(e.name, e.bytes.data(), e.bytes.size());
            }
        }
        CHECK(spoiled);
        CHECK(w.write(path, &error));
        Trainer t(small_config(folder));
        try {
            t.resume(folder);
            CHECK(false);
        } catch (const std::runtime_error& e) {
            std::printf("refused: %s\n", e.what());
            CHECK(contains(e.what(), path) && contains(e.what(), "'" + spoiled_name + "' holds a non-finite value"));
        }
    }
    ::system(("rm -rf " + dir).c_str());
    std::printf("train faults ok\n");
    return 0;
}
