// Denoiser weight export/import through core/tensor_file.h: a round trip (in memory and on
// disk) restores every bit and the same noise predictions, also into a store where the network
// sits at another offset; a different configuration, a missing MLP or a missing config entry
// fails with a clear message and leaves the parameters unchanged.
#include <cstdio>
#include <string>
#include <unistd.h>
#include <vector>

#include "core/rng.h"
#include "core/tensor_file.h"
#include "diffusion/denoiser_file.h"
#include "nn/mlp_file.h"
#include "tests/check.h"

namespace {

bool contains(const std::string& s, const std::string& part) {
    return s.find(part) != std::string::npos;
}

TensorFile parsed(const TensorFileWriter& w) {
    const std::vector<uint8_t> bytes = w.serialize();
    TensorFile f;
    std::string err;
    CHECK(f.parse(bytes.data(), bytes.size(), &err));
    return f;
}

// the store's values, to check that a failed import changed nothing
std::vector<float> values_of(const ParamStore& s) {
    return std::vector<float>(s.values(), s.values() + s.size());
}

}  // namespace

int main() {
    const DenoiserConfig config{2, 6, 24, 8, 5};
    ParamStore source;
    Denoiser net(config, &source);
    Rng rng(31);
    net.init_default(source.values(), &rng);
    TensorFileWriter w;
    denoiser_export(net, source.values(), "actor", &w);
    const TensorFile file = parsed(w);

    // round trip into a network placed after another range of its store
    ParamStore target;
    target.reserve(11);
    Denoiser copy(config, &target);
    Rng other(32);
    copy.init_default(target.values(), &other);
    for (int k = 0; k < 11; ++k) target.values()[k] = float(k);
    std::string err;
    CHECK(denoiser_import(copy, file, "actor", target.values(), &err));
    for (int k = 0; k < 11; ++k) CHECK(target.values()[k] == float(k));
    for (int k = 0; k < net.param_count(); ++k)
        CHECK(target.values()[copy.param_offset() + k] == source.values()[k]);
    // the same predictions
    const int B = 3;
    std::vector<float> x(size_t(B) * 2), cond(size_t(B) * 6);
    for (float& v : x) v = rng.normal();
    for (float& v : cond) v = rng.normal();
    const int steps[B] = {0, 2, 4};
    DenoiserTape t1(net, B), t2(copy, B);
    const float* e1 = net.forward(source.values(), x.data(), steps, cond.data(), B, &t1);
    const float* e2 = copy.forward(target.values(), x.data(), steps, cond.data(), B, &t2);
    for (int k = 0; k < B * 2; ++k) CHECK(e1[k] == e2[k]);

    // on disk
    char path[] = "/tmp/test_diffusion_file_XXXXXX";
    const int fd = mkstemp(path);
    CHECK(fd >= 0);
    close(fd);
    CHECK(w.write(path, &err));
    TensorFile loaded;
    CHECK(loaded.load(path, &err));
    std::remove(path);
    ParamStore disk;
    Denoiser from_disk(config, &disk);
    CHECK(denoiser_import(from_disk, loaded, "actor", disk.values(), &err));
    for (int k = 0; k < net.param_count(); ++k) CHECK(disk.values()[k] == source.values()[k]);

    // another configuration: the message names the fields that differ, nothing changes
    DenoiserConfig wider = config;
    wider.hidden = 32;
    wider.steps = 10;
    ParamStore ws;
    Denoiser wide(wider, &ws);
    const std::vector<float> before = values_of(ws);
    CHECK(!denoiser_import(wide, file, "actor", ws.values(), &err));
    CHECK(contains(err, "hidden 24 in the file but 32") && contains(err, "steps 5 in the file but 10"));
    CHECK(values_of(ws) == before);

    // a wrong prefix, and a file without the trunk: clear errors, nothing changes
    CHECK(!denoiser_import(copy, file, "critic", target.values(), &err) && contains(err, "critic/config"));
    TensorFileWriter partial;
    const int64_t stored[5] = {2, 6, 24, 8, 5};
    partial.add_i64("actor/config", stored, {5});
    mlp_export(net.time_mlp(), source.values(), "actor/time", &partial);
    const std::vector<float> target_before = values_of(target);
    for (int k = 0; k < copy.time_mlp().param_count(); ++k)
        target.values()[copy.param_offset() + k] += 1.0f;   // the time MLP differs from the file's
    const std::vector<float> changed = values_of(target);
    CHECK(!denoiser_import(copy, parsed(partial), "actor", target.values(), &err));
    CHECK(contains(err, "actor/trunk"));
    CHECK(values_of(target) == changed);   // the time MLP was not written either
    CHECK(changed != target_before);
    return 0;
}
