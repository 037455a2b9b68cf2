// Mlp: forward against an independent double forward; every parameter gradient and the input
// gradient against central differences of the double forward, for ReLU, tanh and Mish networks
// (one placed after another network in its store); a chain through two calls of one network
// with two tapes (the diffusion case); backward without parameter gradients; accumulation;
// a full-size 32-300-300-8 network on sampled entries; determinism; the row-major and the
// feature-major layout against each other, bit for bit, with written gradients and input column
// ranges, also on two threads; infer (a forward that keeps no slopes) against forward, bit for
// bit.
#include <cmath>
#include <cstring>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "core/rng.h"
#include "nn/mlp.h"
#include "tests/check.h"
#include "tests/nn_reference.h"

namespace {

// the float backward against central differences (step 1e-6, error ~1e-10) of the double
// forward; the float gradients carry the rounding of sums of up to 300 O(1) terms (seen below
// 6e-7 relative)
void check_close(double got, double want) {
    CHECK_NEAR(got, want, 5e-6 * (1.0 + std::fabs(want)));
}

// checks one network on a batch; indices: which parameter entries (of the store) to check by
// finite differences (all of the network's when empty)
void check_network(const Mlp& net, ParamStore* store, int B, int max_batch, Rng* rng,
                   std::vector<int> indices = {}) {
    net.init_default(store->values(), rng);
    const std::vector<float> x = random_floats(size_t(B) * net.in_dim(), 2.0f, rng);
    const std::vector<float> dy = random_floats(size_t(B) * net.out_dim(), 1.0f, rng);
    MlpTape tape(net, max_batch);

    // forward against double, and the output kept by the tape
    const float* y = net.forward(store->values(), x.data(), B, &tape);
    CHECK(y == tape.output() && tape.batch() == B);
    std::vector<double> p = to_double(store->values(), size_t(store->size()));
    std::vector<double> xd = to_double(x.data(), x.size());
    const std::vector<double> dyd = to_double(dy.data(), dy.size());
    const std::vector<double> y_ref = ref_mlp_forward(net, p, xd, B);
    for (size_t i = 0; i < y_ref.size(); ++i)
        CHECK_NEAR(y[i], y_ref[i], 1e-5 * (1 + std::fabs(y_ref[i])));

    // backward into zeroed gradients
    store->zero_grad();
    std::vector<float> dx(x.size());
    net.backward(store->values(), store->grads(), &tape, dy.data(), dx.data());

    auto loss = [&]() { return weighted_sum(ref_mlp_forward(net, p, xd, B), dyd); };
    if (indices.empty())
        for (int i = 0; i < net.param_count(); ++i) indices.push_back(net.param_offset() + i);
    for (int i : indices)
        check_close(store->grads()[i], central_difference(&p[size_t(i)], 1e-6, loss));
    // entries outside the network's range are untouched
    for (int i = 0; i < net.param_offset(); ++i) CHECK(store->grads()[i] == 0.0f);
    const size_t input_checks = indices.size() < 40 ? 12 : xd.size();
    for (size_t i = 0; i < xd.size() && i < input_checks; ++i)
        check_close(dx[i], central_difference(&xd[i], 1e-6, loss));

    // without parameter gradients: the same dx bits, gradients untouched
    std::vector<float> saved(store->grads(), store->grads() + store->size());
    std::vector<float> dx2(x.size());
    net.backward(store->values(), nullptr, &tape, dy.data(), dx2.data());
    for (size_t i = 0; i < dx.size(); ++i) CHECK(dx2[i] == dx[i]);
    for (int i = 0; i < store->size(); ++i) CHECK(store->grads()[i] == saved[size_t(i)]);

    // a second backward of the same tape adds the same gradients again: twice, up to the
    // rounding of sums over the batch
    net.backward(store->values(), store->grads(), &tape, dy.data(), nullptr);
    for (int i = 0; i < store->size(); ++i) {
        const double twice = 2.0 * saved[size_t(i)];
        CHECK_NEAR(store->grads()[i], twice, 1e-6 * (1.0 + std::fabs(twice)) * (1 + B / 16));
    }
}

bool same_bits(const float* a, const float* b, size_t n) {
    return std::memcmp(a, b, n * sizeof(float)) == 0;
}

// the row-major and the feature-major layout (tapes forced to each) give the same bits: outputs,
// input gradients (all columns, and a range), parameter gradients written and added; a written
// gradient equals one added into zeros, and a column range equals that slice of the full one
void check_layouts(const std::vector<int>& sizes, Activation hidden, Activation output, int B,
                   Rng* rng) {
    ParamStore store;
    Mlp net(sizes, hidden, output, &store);
    net.init_default(store.values(), rng);
    const int in = net.in_dim(), out = net.out_dim();
    const std::vector<float> x = random_floats(size_t(B) * in, 2.0f, rng);
    const std::vector<float> dy = random_floats(size_t(B) * out, 1.0f, rng);
    MlpTape rows(net, B + 3, B + 1), cols(net, B + 3, 1);
    const float* y_rows = net.forward(store.values(), x.data(), B, &rows);
    const float* y_cols = net.forward(store.values(), x.data(), B, &cols);
    CHECK(!rows.columns() && cols.columns());
    CHECK(same_bits(y_rows, y_cols, size_t(B) * out));
    // infer (no slopes kept) gives the same bits in both layouts, on tapes of their own
    {
        MlpTape infer_rows(net, B + 3, B + 1), infer_cols(net, B + 3, 1);
        CHECK(same_bits(net.infer(store.values(), x.data(), B, &infer_rows), y_rows, size_t(B) * out));
        CHECK(same_bits(net.infer(store.values(), x.data(), B, &infer_cols), y_rows, size_t(B) * out));
    }

    const size_t n = size_t(store.size());
    std::vector<float> dx_rows(size_t(B) * in), dx_cols(size_t(B) * in);
    // added into zeros
    store.zero_grad();
    net.backward(store.values(), store.grads(), &rows, dy.data(), dx_rows.data());
    const std::vector<float> added(store.grads(), store.grads() + n);
    store.zero_grad();
    net.backward(store.values(), store.grads(), &cols, dy.data(), dx_cols.data());
    CHECK(same_bits(store.grads(), added.data(), n));
    CHECK(same_bits(dx_rows.data(), dx_cols.data(), dx_rows.size()));
    // written over whatever was there
    const MlpBackwardOptions overwrite{true, 0, -1};
    for (MlpTape* tape : {&rows, &cols}) {
        for (size_t i = 0; i < n; ++i) store.grads()[i] = 5.0f;
        net.backward(store.values(), store.grads(), tape, dy.data(), nullptr, overwrite);
        CHECK(same_bits(store.grads(), added.data(), n));
    }
    // input columns [1, in - 1) only, without parameter gradients
    const int begin = 1, end = in - 1, width = end - begin;
    for (MlpTape* tape : {&rows, &cols}) {
        std::vector<float> part(size_t(B) * width);
        net.backward(store.values(), nullptr, tape, dy.data(), part.data(),
                     MlpBackwardOptions{false, begin, end});
        for (int b = 0; b < B; ++b)
            CHECK(same_bits(&part[size_t(b) * width], &dx_rows[size_t(b) * in + begin], size_t(width)));
    }
}

}  // namespace

int main() {
    Rng rng(11);
    // ReLU hidden, linear output, behind another network in the same store
    {
        ParamStore store;
        Mlp first({2, 3}, Activation::none, Activation::none, &store);
        Mlp net({5, 7, 6, 3}, Activation::relu, Activation::none, &store);
        CHECK(net.param_offset() == first.param_count());
        CHECK(net.param_count() == 7 * 5 + 7 + 6 * 7 + 6 + 3 * 6 + 3);
        CHECK(store.size() == first.param_count() + net.param_count());
        check_network(net, &store, 4, 8, &rng);
    }
    // ReLU hidden, tanh output (the actor)
    {
        ParamStore store;
        Mlp net({4, 6, 2}, Activation::relu, Activation::tanh, &store);
        check_network(net, &store, 5, 5, &rng);
    }
    // Mish hidden (the denoiser trunk), and Mish after a single layer
    {
        ParamStore store;
        Mlp net({5, 8, 8, 8, 3}, Activation::mish, Activation::none, &store);
        check_network(net, &store, 3, 4, &rng);
        ParamStore store2;
        Mlp one({3, 4}, Activation::none, Activation::mish, &store2);
        check_network(one, &store2, 2, 2, &rng);
    }
    // tanh hidden and output
    {
        ParamStore store;
        Mlp net({3, 5, 4}, Activation::tanh, Activation::tanh, &store);
        check_network(net, &store, 6, 6, &rng);
    }
    // full size 32-300-300-8 ReLU at batch 128: sampled entries of every W and b
    {
        ParamStore store;
        Mlp net({32, 300, 300, 8}, Activation::relu, Activation::none, &store);
        std::vector<int> indices;
        for (int l = 0; l < net.layer_count(); ++l) {
            const MlpLayer& L = net.layer(l);
            for (int k = 0; k < 4; ++k) {
                indices.push_back(L.weight + int(rng.below(uint64_t(L.out * L.in))));
                indices.push_back(L.bias + int(rng.below(uint64_t(L.out))));
            }
        }
        check_network(net, &store, 128, 128, &rng, indices);
    }

    // a chain y = f(f(x)) through one network with two tapes: the gradient of the outer call's
    // input feeds the inner call's backward, and both add into the same parameter gradients
    {
        ParamStore store;
        Mlp f({3, 8, 3}, Activation::mish, Activation::none, &store);
        f.init_default(store.values(), &rng);
        const int B = 4;
        const std::vector<float> x = random_floats(size_t(B) * 3, 1.5f, &rng);
        const std::vector<float> dy = random_floats(size_t(B) * 3, 1.0f, &rng);
        MlpTape inner(f, B), outer(f, B);
        const float* h = f.forward(store.values(), x.data(), B, &inner);
        const float* y = f.forward(store.values(), h, B, &outer);
        std::vector<double> p = to_double(store.values(), size_t(store.size()));
        std::vector<double> xd = to_double(x.data(), x.size());
        const std::vector<double> dyd = to_double(dy.data(), dy.size());
        auto chain = [&]() { return ref_mlp_forward(f, p, ref_mlp_forward(f, p, xd, B), B); };
        const std::vector<double> y_ref = chain();
        for (size_t i = 0; i < y_ref.size(); ++i) CHECK_NEAR(y[i], y_ref[i], 1e-5);

        store.zero_grad();
        std::vector<float> dh(size_t(B) * 3), dx(size_t(B) * 3);
        f.backward(store.values(), store.grads(), &outer, dy.data(), dh.data());
        f.backward(store.values(), store.grads(), &inner, dh.data(), dx.data());
        auto loss = [&]() { return weighted_sum(chain(), dyd); };
        for (int i = 0; i < store.size(); ++i)
            check_close(store.grads()[i], central_difference(&p[size_t(i)], 1e-6, loss));
        for (size_t i = 0; i < xd.size(); ++i)
            check_close(dx[i], central_difference(&xd[i], 1e-6, loss));
    }

    // determinism: the same inputs give the same bits, on a copied store and a copied tape
    {
        ParamStore store;
        Mlp net({6, 16, 16, 2}, Activation::relu, Activation::tanh, &store);
        net.init_default(store.values(), &rng);
        const std::vector<float> x = random_floats(6 * 9, 1.0f, &rng);
        MlpTape tape(net, 16);
        const std::vector<float> y1(net.forward(store.values(), x.data(), 9, &tape),
                                    tape.output() + 9 * 2);
        const ParamStore copy = store;
        MlpTape tape_copy = tape;
        const float* y2 = net.forward(copy.values(), x.data(), 9, &tape_copy);
        for (size_t i = 0; i < y1.size(); ++i) CHECK(y1[i] == y2[i]);
        // a smaller batch on the same tape gives the same rows
        const float* y3 = net.forward(store.values(), x.data(), 4, &tape);
        for (int i = 0; i < 4 * 2; ++i) CHECK(y3[i] == y1[size_t(i)]);
    }
    // both layouts, every activation, batches that do and do not fill column panels
    check_layouts({5, 7, 6, 3}, Activation::relu, Activation::none, 20, &rng);
    check_layouts({4, 9, 2}, Activation::relu, Activation::tanh, 37, &rng);
    check_layouts({5, 8, 8, 8, 3}, Activation::mish, Activation::none, 33, &rng);
    check_layouts({3, 5, 4}, Activation::tanh, Activation::tanh, 16, &rng);
    check_layouts({40, 300, 300, 1}, Activation::relu, Activation::none, 128, &rng);
#ifdef _OPENMP
    // on two threads the feature-major layout splits its Mish and tanh passes (256 x 128
    // elements) over them, by ranges of units; the row-major layout does not
    const int threads_before = omp_get_max_threads();
    omp_set_num_threads(2);
    check_layouts({40, 256, 256, 8}, Activation::mish, Activation::none, 128, &rng);
    check_layouts({24, 256, 200, 4}, Activation::tanh, Activation::tanh, 128, &rng);
    omp_set_num_threads(threads_before);
#endif
    std::printf("nn mlp ok\n");
    return 0;
}
