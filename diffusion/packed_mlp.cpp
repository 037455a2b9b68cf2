#include "diffusion/packed_mlp.h"

#include <cassert>
#include <cstdint>

#include "diffusion/packed_linear.h"

namespace {

constexpr int kLineFloats = 16;   // one 64-byte cache line

int whole_lines(int floats) { return (floats + kLineFloats - 1) / kLineFloats * kLineFloats; }

}  // namespace

PackedMlp::PackedMlp(const Mlp& net, int max_batch) : max_batch_(max_batch) {
    assert(max_batch >= 1);
    size_t floats = 0;
    for (int l = 0; l < net.layer_count(); ++l) {
        const MlpLayer& m = net.layer(l);
        Layer layer;
        layer.in = m.in, layer.out = m.out;
        layer.weight = m.weight, layer.bias = m.bias;
        layer.ld = whole_lines(m.out);
        layer.packed = floats;
        layer.act = net.activation(l);
        floats += size_t(m.in + 1) * size_t(layer.ld);   // W^T, then b on a line of its own
        layers_.push_back(layer);
    }
    // (the padding columns past out are never read); one line more to align the first
    weights_.assign(floats + kLineFloats, 0.0f);
    const size_t rows = size_t(max_batch) * size_t(net.max_width());
    pre_.assign(rows, 0.0f);
    post_.assign(rows, 0.0f);
}

void PackedMlp::pack(const float* params) {
    const uintptr_t address = reinterpret_cast<uintptr_t>(weights_.data());
    first_line_ = (kLineFloats - address / sizeof(float) % kLineFloats) % kLineFloats;
    float* base = weights_.data() + first_line_;
    for (const Layer& l : layers_) {
        float* wt = base + l.packed;
        transpose_weights(params + l.weight, l.out, l.in, wt, l.ld);
        const float* b = params + l.bias;
        float* packed_b = wt + size_t(l.in) * size_t(l.ld);
        for (int j = 0; j < l.out; ++j) packed_b[j] = b[j];
    }
}

const float* PackedMlp::forward(const float* x, int B) {
    assert(B >= 1 && B <= max_batch_);
    // each layer writes into the buffer its input is not in, its activation into the other one
    const float* base = weights_.data() + first_line_;
    const float* in = x;
    for (const Layer& l : layers_) {
        const float* wt = base + l.packed;
        float* z = in == pre_.data() ? post_.data() : pre_.data();
        packed_linear_forward(in, wt, l.ld, wt + size_t(l.in) * size_t(l.ld), B, l.in, l.out, z);
        if (l.act == Activation::none) {
            in = z;
            continue;
        }
        float* y = z == pre_.data() ? post_.data() : pre_.data();
        activation_forward(l.act, z, y, B * l.out);
        in = y;
    }
    return in;
}
