// Mlp weight export/import through core/tensor_file.h: a round trip (in memory and on disk)
// restores every bit; mismatched sizes, activations and prefixes fail with a clear message and
// leave the parameters unchanged.
#include <cstdio>
#include <string>
#include <unistd.h>
#include <vector>

#include "core/rng.h"
#include "core/tensor_file.h"
#include "nn/mlp_file.h"
#include "tests/check.h"

namespace {

bool contains(const std::string& s, const std::string& part) {
    return s.find(part) != std::string::npos;
}

// the file of net's weights under prefix, parsed back from its bytes
TensorFile parsed(const Mlp& net, const float* params, const std::string& prefix) {
    TensorFileWriter w;
    mlp_export(net, params, prefix, &w);
    const std::vector<uint8_t> bytes = w.serialize();
    TensorFile f;
    std::string err;
    CHECK(f.parse(bytes.data(), bytes.size(), &err));
    return f;
}

}  // namespace

int main() {
    const std::vector<int> sizes = {6, 10, 4};
    ParamStore source;
    Mlp net(sizes, Activation::relu, Activation::tanh, &source);
    Rng rng(8);
    net.init_default(source.values(), &rng);

    // round trip in memory into a network placed after another one in its store
    {
        const TensorFile f = parsed(net, source.values(), "actor");
        CHECK(f.find("actor/sizes") && f.find("actor/layer0/W") && f.find("actor/layer1/b"));
        ParamStore target;
        Mlp other({3, 3}, Activation::none, Activation::none, &target);
        Mlp copy(sizes, Activation::relu, Activation::tanh, &target);
        std::string err;
        CHECK(mlp_import(copy, f, "actor", target.values(), &err));
        for (int i = 0; i < net.param_count(); ++i)
            CHECK(target.values()[copy.param_offset() + i] == source.values()[i]);
        for (int i = 0; i < other.param_count(); ++i) CHECK(target.values()[i] == 0.0f);
    }
    // round trip through a file on disk
    {
        const std::string path = "/tmp/hidi_test_nn_mlp_file_" + std::to_string(getpid()) + ".bin";
        TensorFileWriter w;
        mlp_export(net, source.values(), "critic/q1", &w);
        std::string err;
        CHECK(w.write(path, &err));
        TensorFile f;
        CHECK(f.load(path, &err));
        std::remove(path.c_str());
        ParamStore target;
        Mlp copy(sizes, Activation::relu, Activation::tanh, &target);
        CHECK(mlp_import(copy, f, "critic/q1", target.values(), &err));
        for (int i = 0; i < net.param_count(); ++i) CHECK(target.values()[i] == source.values()[i]);
    }
    // mismatches: clear errors, parameters unchanged
    {
        const TensorFile f = parsed(net, source.values(), "actor");
        std::string err;
        ParamStore s1;
        Mlp wider({6, 12, 4}, Activation::relu, Activation::tanh, &s1);
        s1.values()[0] = 0.25f;
        CHECK(!mlp_import(wider, f, "actor", s1.values(), &err));
        CHECK(contains(err, "[6, 10, 4]") && contains(err, "[6, 12, 4]"));
        CHECK(s1.values()[0] == 0.25f);

        ParamStore s2;
        Mlp untanh(sizes, Activation::relu, Activation::none, &s2);
        CHECK(!mlp_import(untanh, f, "actor", s2.values(), &err));
        CHECK(contains(err, "output_activation") && contains(err, "tanh") && contains(err, "none"));
        for (int i = 0; i < s2.size(); ++i) CHECK(s2.values()[i] == 0.0f);

        ParamStore s3;
        Mlp mish(sizes, Activation::mish, Activation::tanh, &s3);
        CHECK(!mlp_import(mish, f, "actor", s3.values(), &err));
        CHECK(contains(err, "hidden_activation") && contains(err, "relu") && contains(err, "mish"));

        ParamStore s4;
        Mlp same(sizes, Activation::relu, Activation::tanh, &s4);
        CHECK(!mlp_import(same, f, "critic", s4.values(), &err));
        CHECK(contains(err, "critic/sizes"));
        for (int i = 0; i < s4.size(); ++i) CHECK(s4.values()[i] == 0.0f);
    }
    // a file whose sizes match but a layer is missing fails without writing anything
    {
        TensorFileWriter w;
        const int64_t sz[3] = {6, 10, 4};
        w.add_i64("actor/sizes", sz, {3});
        w.add_bytes("actor/hidden_activation", "relu", 4);
        w.add_bytes("actor/output_activation", "tanh", 4);
        w.add_f32("actor/layer0/W", source.values() + net.layer(0).weight, {10, 6});
        w.add_f32("actor/layer0/b", source.values() + net.layer(0).bias, {10});
        const std::vector<uint8_t> bytes = w.serialize();
        TensorFile f;
        std::string err;
        CHECK(f.parse(bytes.data(), bytes.size(), &err));
        ParamStore target;
        Mlp copy(sizes, Activation::relu, Activation::tanh, &target);
        CHECK(!mlp_import(copy, f, "actor", target.values(), &err));
        CHECK(contains(err, "actor/layer1/W"));
        for (int i = 0; i < target.size(); ++i) CHECK(target.values()[i] == 0.0f);
    }
    std::printf("nn mlp_file ok\n");
    return 0;
}
