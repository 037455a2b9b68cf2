// Built by the constrained build (make EMBED=1: -Os, no OpenMP, no MuJoCo, no exceptions or
// RTTI): loads a network from a weight file written by an independent implementation
// (tests/data/make_mlp_golden.py, numpy) and checks its forward pass against numpy's outputs.
#include <cstdio>
#include <string>
#include <vector>

#include "core/tensor_file.h"
#include "nn/mlp.h"
#include "nn/mlp_file.h"
#include "tests/check.h"

int main() {
    const std::string path = "tests/data/mlp_golden.bin";
    TensorFile file;
    std::string error;
    if (!file.load(path, &error)) {
        std::fprintf(stderr, "%s\n", error.c_str());
        return 1;
    }
    std::vector<int64_t> sizes(4);
    CHECK(file.read_i64("mlp/sizes", sizes.data(), {4}, &error));
    ParamStore params;
    const Mlp net({int(sizes[0]), int(sizes[1]), int(sizes[2]), int(sizes[3])}, Activation::relu,
                  Activation::tanh, &params);
    CHECK(mlp_import(net, file, "mlp", params.values(), &error));
    const int B = 5, in = int(sizes[0]), out = int(sizes[3]);
    std::vector<float> x(size_t(B * in));
    std::vector<double> expected(size_t(B * out));
    CHECK(file.read_f32("input", x.data(), {uint64_t(B), uint64_t(in)}, &error));
    CHECK(file.read_f64("expected", expected.data(), {uint64_t(B), uint64_t(out)}, &error));
    MlpTape tape(net, B);
    const float* y = net.forward(params.values(), x.data(), B, &tape);
    for (int i = 0; i < B * out; ++i) CHECK_NEAR(y[i], expected[size_t(i)], 2e-6);
    // a network of another shape is refused with a message
    ParamStore other_params;
    const Mlp other({in, 8, out}, Activation::relu, Activation::tanh, &other_params);
    CHECK(!mlp_import(other, file, "mlp", other_params.values(), &error));
    CHECK(!error.empty());
    std::printf("forward from %s matches the reference (%d x %d outputs)\n", path.c_str(), B, out);
    return 0;
}
