// Fuzzing of the loaders behind the tensor file checksum, seeded and bounded: mlp_import,
// denoiser_import, SparseGp::load, Td3::load and the replay buffers' load read mutated files
// with a correct CRC (entries dropped, duplicated, renamed, retyped, reshaped, resized, values
// at the edges; byte edits with the CRC recomputed), and task_state_from_bytes reads mutated
// byte strings. A load that fails must leave a message and the object exactly as it was; one
// that succeeds must leave an object whose own saved state loads back to the same bytes, and
// (where the loader copies entries verbatim) whose saved entries are those of the file.
#include "core/rng.h"
#include "core/tensor_file.h"
#include "diffusion/denoiser.h"
#include "diffusion/denoiser_file.h"
#include "env/task_state.h"
#include "gp/sparse_gp.h"
#include "nn/mlp.h"
#include "nn/mlp_file.h"
#include "nn/params.h"
#include "rl/replay_buffer.h"
#include "rl/td3.h"
#include "tests/check.h"
#include "tests/fuzz_mutate.h"

#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace {

// what the fuzz loop needs of one loader: load from a file, and the object's saved state
struct Loader {
    std::string name;
    std::function<bool(const TensorFile&, std::string*)> load;
    std::function<void(TensorFileWriter*)> save;
    bool verbatim;   // the loader copies entries as they are, so saved entries equal the file's
};

std::vector<uint8_t> saved_bytes(const Loader& loader) {
    TensorFileWriter w;
    loader.save(&w);
    return w.serialize();
}

std::vector<TensorEntry> parsed_entries(const std::vector<uint8_t>& bytes) {
    TensorFile f;
    std::string error;
    CHECK(f.parse(bytes.data(), bytes.size(), &error));
    return f.entries();
}

struct Counts {
    int cases = 0;
    int layer_rejected = 0;   // failed in the tensor file parser
    int loaded = 0;
    int load_rejected = 0;
};

// cases mutations of the object's own saved file through loader.load, checking each outcome
Counts fuzz_loader(const Loader& loader, int cases, Rng* rng) {
    const std::vector<uint8_t> valid = saved_bytes(loader);
    const std::vector<TensorEntry> valid_entries = parsed_entries(valid);
    Counts counts;
    for (int i = 0; i < cases; ++i) {
        // mostly entry-level edits, which keep the file well formed; some byte edits
        std::vector<uint8_t> bytes;
        if (rng->below(4) != 0) {
            std::vector<TensorEntry> entries = valid_entries;
            for (uint64_t k = 1 + rng->below(3); k > 0; --k) fuzz::mutate_entries(&entries, rng);
            bytes = fuzz::serialize_entries(entries);
        } else {
            bytes = fuzz::mutate_bytes(valid, rng);
            fuzz::fix_crc(&bytes);
        }
        ++counts.cases;
        TensorFile file;
        std::string error;
        if (!file.parse(bytes.data(), bytes.size(), &error)) {
            ++counts.layer_rejected;
            continue;
        }
        const std::vector<uint8_t> before = saved_bytes(loader);
        error.clear();
        if (!loader.load(file, &error)) {
            if (error.empty() || saved_bytes(loader) != before) {
                std::fprintf(stderr, "%s: case %d failed %s\n", loader.name.c_str(), i,
                             error.empty() ? "without a message" : "but changed the object");
                CHECK(false);
            }
            ++counts.load_rejected;
            continue;
        }
        ++counts.loaded;
        // what was loaded saves, and loads back to the same state
        const std::vector<uint8_t> after = saved_bytes(loader);
        if (loader.verbatim) {
            for (const TensorEntry& e : parsed_entries(after)) {
                const TensorEntry* in_file = file.find(e.name);
                CHECK(in_file && in_file->dtype == e.dtype && in_file->shape == e.shape &&
                      in_file->bytes == e.bytes);
            }
        }
        TensorFile again;
        CHECK(again.parse(after.data(), after.size(), &error));
        CHECK(loader.load(again, &error));
        CHECK(saved_bytes(loader) == after);
    }
    // the unmutated file still loads
    TensorFile f;
    std::string error;
    CHECK(f.parse(valid.data(), valid.size(), &error) && loader.load(f, &error));
    return counts;
}

void report(const std::string& name, const Counts& c) {
    std::printf("%-18s %5d cases: %5d rejected by the file parser, %5d by the loader, %5d loaded\n",
                name.c_str(), c.cases, c.layer_rejected, c.load_rejected, c.loaded);
}

void fill_random(float* v, int n, Rng* rng) {
    for (int i = 0; i < n; ++i) v[i] = rng->normal();
}

}  // namespace

int main() {
    Rng rng(4242);

    // nn: an MLP
    {
        ParamStore store;
        const int pad = store.reserve(3);   // the network does not start at offset 0
        Mlp net({5, 7, 3}, Activation::relu, Activation::tanh, &store);
        net.init_default(store.values(), &rng);
        std::vector<float> params(store.values(), store.values() + store.size());
        params[size_t(pad)] = 9.0f;
        const Loader loader{"mlp_import",
                            [&](const TensorFile& f, std::string* e) { return mlp_import(net, f, "net", params.data(), e); },
                            [&](TensorFileWriter* w) { mlp_export(net, params.data(), "net", w); },
                            true};
        report(loader.name, fuzz_loader(loader, 4000, &rng));
        CHECK(params[size_t(pad)] == 9.0f);
    }

    // diffusion: a denoiser
    {
        DenoiserConfig config;
        config.x_dim = 2;
        config.cond_dim = 3;
        config.hidden = 8;
        config.t_dim = 4;
        config.steps = 3;
        ParamStore store;
        Denoiser net(config, &store);
        net.init_default(store.values(), &rng);
        std::vector<float> params(store.values(), store.values() + store.size());
        const Loader loader{"denoiser_import",
                            [&](const TensorFile& f, std::string* e) { return denoiser_import(net, f, "actor", params.data(), e); },
                            [&](TensorFileWriter* w) { denoiser_export(net, params.data(), "actor", w); },
                            true};
        report(loader.name, fuzz_loader(loader, 4000, &rng));
    }

    // gp: a fitted sparse GP; after a load it must still predict without faults
    {
        SparseGpConfig config;
        config.num_inducing = 4;
        config.adam_steps = 2;
        SparseGp gp(3, 2, 16, config);
        std::vector<double> X(16 * 3), Y(16 * 2);
        for (double& x : X) x = rng.normal_double();
        for (size_t i = 0; i < 16; ++i) {
            Y[2 * i] = X[3 * i] - X[3 * i + 1];
            Y[2 * i + 1] = 0.5 * X[3 * i + 2];
        }
        std::string error;
        CHECK(gp.fit(X.data(), Y.data(), 16, rng, &error));
        double mean[4], var[2];
        const Loader loader{"SparseGp::load",
                            [&](const TensorFile& f, std::string* e) {
                                if (!gp.load(f, "gp", e)) return false;
                                gp.predict(X.data(), 2, mean, var);
                                return true;
                            },
                            [&](TensorFileWriter* w) { gp.save("gp", w); },
                            false};
        report(loader.name, fuzz_loader(loader, 3000, &rng));
    }

    // rl: TD3 and both replay buffers
    {
        Td3Config config;
        config.input_dim = 4;
        config.action_dim = 2;
        config.action_bound = {1.0f, 0.5f};
        config.hidden = 6;
        config.max_batch = 4;
        Td3 td3(config, &rng);
        const Loader loader{"Td3::load",
                            [&](const TensorFile& f, std::string* e) { return td3.load(f, "td3", e); },
                            [&](TensorFileWriter* w) { td3.save(w, "td3"); },
                            true};
        report(loader.name, fuzz_loader(loader, 2000, &rng));
    }
    {
        LowReplayBuffer low(8, 3, 2, 2);
        float s[3], g[2], a[2], s2[3], g2[2];
        for (int t = 0; t < 11; ++t) {   // wrapped around once
            fill_random(s, 3, &rng);
            fill_random(g, 2, &rng);
            fill_random(a, 2, &rng);
            fill_random(s2, 3, &rng);
            fill_random(g2, 2, &rng);
            low.add(s, g, a, rng.normal(), s2, g2, t % 4 == 3);
        }
        const Loader loader{"LowReplayBuffer",
                            [&](const TensorFile& f, std::string* e) { return low.load(f, "low", e); },
                            [&](TensorFileWriter* w) { low.save(w, "low"); },
                            true};
        report(loader.name, fuzz_loader(loader, 3000, &rng));
    }
    {
        HighReplayBuffer high(8, 3, 2, 2, 2, 3);
        float s[3], goal[2], sub[2], s2[3], states[9], actions[6];
        for (int t = 0; t < 5; ++t) {   // partly filled
            fill_random(s, 3, &rng);
            fill_random(goal, 2, &rng);
            fill_random(sub, 2, &rng);
            fill_random(s2, 3, &rng);
            fill_random(states, 9, &rng);
            fill_random(actions, 6, &rng);
            high.add(s, goal, sub, rng.normal(), s2, t == 4, states, actions);
        }
        const Loader loader{"HighReplayBuffer",
                            [&](const TensorFile& f, std::string* e) { return high.load(f, "high", e); },
                            [&](TensorFileWriter* w) { high.save(w, "high"); },
                            true};
        report(loader.name, fuzz_loader(loader, 3000, &rng));
    }

    // env: task state bytes (no checksum of their own); strict, so a success reproduces the bytes
    {
        TaskState state;
        state.qpos.assign(7, 0.25);
        state.qvel.assign(6, -1.0);
        state.qacc_warmstart.assign(6, 3.0);
        state.desired_goal = {4.0f, -2.0f};
        state.time = 1.5;
        state.step = 17;
        state.reached = true;
        state.rng = Rng(9).state();
        const std::vector<uint8_t> valid = task_state_to_bytes(state);
        TaskState target;
        CHECK(task_state_from_bytes(valid.data(), valid.size(), &target, nullptr));
        CHECK(task_state_to_bytes(target) == valid);
        Counts counts;
        for (int i = 0; i < 20000; ++i) {
            std::vector<uint8_t> bytes = valid;
            for (uint64_t k = 1 + rng.below(3); k > 0; --k) bytes = fuzz::mutate_bytes(bytes, &rng);
            const std::vector<uint8_t> before = task_state_to_bytes(target);
            std::string error;
            ++counts.cases;
            if (task_state_from_bytes(bytes.data(), bytes.size(), &target, &error)) {
                CHECK(task_state_to_bytes(target) == bytes);
                ++counts.loaded;
            } else {
                CHECK(!error.empty());
                CHECK(task_state_to_bytes(target) == before);
                ++counts.load_rejected;
            }
        }
        // every truncation fails
        for (size_t n = 0; n < valid.size(); ++n) {
            std::string error;
            CHECK(!task_state_from_bytes(valid.data(), n, &target, &error) && !error.empty());
            ++counts.cases;
        }
        // a zero random stream (its normal draws would never return) and flags other than 0
        // and 1 are rejected
        TaskState bad = state;
        for (uint64_t& w : bad.rng.s) w = 0;
        std::vector<uint8_t> bytes = task_state_to_bytes(bad);
        std::string error;
        CHECK(!task_state_from_bytes(bytes.data(), bytes.size(), &target, &error));
        CHECK(error.find("random stream") != std::string::npos);
        bad = state;
        bad.rng.has_spare = 2;
        bytes = task_state_to_bytes(bad);
        CHECK(!task_state_from_bytes(bytes.data(), bytes.size(), &target, &error));
        bad.rng.has_spare = 1;
        bad.rng.spare = std::numeric_limits<double>::infinity();
        bytes = task_state_to_bytes(bad);
        CHECK(!task_state_from_bytes(bytes.data(), bytes.size(), &target, &error));
        bytes = valid;
        const size_t reached_at = bytes.size() - 4 - 8 - 32 - 4;   // before s, spare and has_spare
        CHECK(bytes[reached_at] == 1);
        bytes[reached_at] = 2;
        CHECK(!task_state_from_bytes(bytes.data(), bytes.size(), &target, &error));
        bytes[reached_at] = 0;
        CHECK(task_state_from_bytes(bytes.data(), bytes.size(), &target, &error) && !target.reached);
        counts.cases += 5;
        report("task_state", counts);
        CHECK(counts.loaded > 0 && counts.load_rejected > 0);
    }
    return 0;
}
