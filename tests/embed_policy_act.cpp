// Built by the constrained build (make EMBED=1): loads the committed hidi policy
// tests/data/policy_golden.bin through the C API of diffusion/policy.h and checks its actions
// over the stored episode of inputs against the actions the full build's evaluation-mode
// acting gave (stored beside them; written by
//   bin/tests/test_policy_export --write-golden tests/data/policy_golden.bin).
// The constrained build compiles the same code with -Os and its own GEMM dispatch, so the
// actions agree to a tight tolerance rather than bit for bit. Also: a truncated file, a file
// of another format version and a file whose dimensions do not match its networks are rejected
// with a message.
#include <cstdio>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "core/tensor_file.h"
#include "diffusion/policy.h"
#include "tests/check.h"

namespace {

std::vector<uint8_t> read_file(const char* path) {
    std::vector<uint8_t> bytes;
    FILE* f = std::fopen(path, "rb");
    if (!f) return bytes;
    uint8_t buf[4096];
    for (size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) bytes.insert(bytes.end(), buf, buf + n);
    std::fclose(f);
    return bytes;
}

// the file's entries again, with the i64 entry `name` replaced by value (shape kept)
std::vector<uint8_t> with_i64(const TensorFile& file, const std::string& name, const std::vector<int64_t>& value) {
    TensorFileWriter w;
    for (const TensorEntry& e : file.entries()) {
        if (e.name == name) {
            w.add_i64(e.name, value.data(), e.shape);
            continue;
        }
        switch (e.dtype) {
            case DType::f32: w.add_f32(e.name, reinterpret_cast<const float*>(e.bytes.data()), e.shape); break;
            case DType::f64: w.add_f64(e.name, reinterpret_cast<const double*>(e.bytes.data()), e.shape); break;
            case DType::i64: w.add_i64(e.name, reinterpret_cast<const int64_t*>(e.bytes.data()), e.shape); break;
            case DType::u8: w.add_bytes(e.name, e.bytes.data(), e.bytes.size()); break;
        }
    }
    return w.serialize();
}

// loading bytes fails with a message containing want
void check_rejected(const std::vector<uint8_t>& bytes, std::vector<max_align_t>* memory, const char* want) {
    char error[256] = "";
    HidiPolicy* p = hidi_policy_load(bytes.data(), bytes.size(), memory->data(), memory->size() * sizeof(max_align_t),
                                     error, sizeof error);
    CHECK(p == nullptr);
    std::printf("rejected: %s\n", error);
    CHECK(std::strstr(error, want) != nullptr);
}

}  // namespace

int main() {
    const char* path = "tests/data/policy_golden.bin";
    const std::vector<uint8_t> bytes = read_file(path);
    CHECK(!bytes.empty());
    TensorFile file;
    std::string error;
    CHECK(file.parse(bytes.data(), bytes.size(), &error));
    int64_t dims[6], seed = 0;
    CHECK(file.read_i64("policy/dims", dims, {6}, &error));
    CHECK(file.read_i64("golden/seed", &seed, {1}, &error));
    const TensorEntry* obs_entry = file.find("golden/obs");
    CHECK(obs_entry && obs_entry->shape.size() == 2);
    const int steps = int(obs_entry->shape[0]), S = int(dims[0]), goal_dim = int(dims[1]), A = int(dims[3]);
    std::vector<float> obs(size_t(steps) * S), goal(static_cast<size_t>(goal_dim)), expected(size_t(steps) * A);
    CHECK(file.read_f32("golden/obs", obs.data(), {uint64_t(steps), uint64_t(S)}, &error));
    CHECK(file.read_f32("golden/goal", goal.data(), {uint64_t(goal_dim)}, &error));
    CHECK(file.read_f32("golden/actions", expected.data(), {uint64_t(steps), uint64_t(A)}, &error));

    // load into a caller-owned block and act over the stored episode
    const size_t need = hidi_policy_memory_size(bytes.data(), bytes.size());
    std::vector<max_align_t> memory(need / sizeof(max_align_t) + 1);
    char message[256] = "";
    HidiPolicy* p = hidi_policy_load(bytes.data(), bytes.size(), memory.data(), memory.size() * sizeof(max_align_t),
                                     message, sizeof message);
    if (!p) std::fprintf(stderr, "%s\n", message);
    CHECK(p != nullptr);
    CHECK(hidi_policy_obs_dim(p) == S && hidi_policy_goal_dim(p) == goal_dim && hidi_policy_action_dim(p) == A);
    std::vector<float> action(static_cast<size_t>(A));
    double worst = 0;
    for (int round = 0; round < 2; ++round) {   // a reset replays the episode exactly
        hidi_policy_reset(p, uint64_t(seed));
        for (int t = 0; t < steps; ++t) {
            hidi_policy_act(p, obs.data() + size_t(t) * S, goal.data(), action.data());
            for (int a = 0; a < A; ++a) {
                const double want = expected[size_t(t) * A + a];
                CHECK_NEAR(action[size_t(a)], want, 1e-4 * (1.0 + std::fabs(want)));
                const double d = std::fabs(action[size_t(a)] - want);
                if (d > worst) worst = d;
            }
        }
    }
    hidi_policy_release(p);
    std::printf("%d steps of %s match the full build's actions (largest difference %.3g)\n", steps, path, worst);

    // bad files and memory are refused with a message
    check_rejected(std::vector<uint8_t>(bytes.begin(), bytes.begin() + bytes.size() / 2), &memory, "truncated");
    check_rejected(with_i64(file, "policy/format", {2}), &memory, "policy format 2 is not supported");
    check_rejected(with_i64(file, "policy/dims", {dims[0] + 1, dims[1], dims[2], dims[3], dims[4], dims[5]}), &memory,
                   "policy/controller");
    char small_error[128] = "";
    CHECK(hidi_policy_load(bytes.data(), bytes.size(), memory.data(), need - 1, small_error, sizeof small_error) == nullptr);
    CHECK(std::strstr(small_error, "memory must hold") != nullptr);
    return 0;
}
