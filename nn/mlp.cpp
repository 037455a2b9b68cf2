#include "nn/mlp.h"

#include <cassert>
#include <cstring>

#include "nn/init.h"
#include "nn/linear.h"

Mlp::Mlp(const std::vector<int>& sizes, Activation hidden, Activation output, ParamStore* store)
    : sizes_(sizes), hidden_(hidden), output_(output) {
    assert(sizes.size() >= 2);
    int count = 0;
    for (size_t l = 0; l + 1 < sizes.size(); ++l) {
        assert(sizes[l] > 0 && sizes[l + 1] > 0);
        count += sizes[l + 1] * sizes[l] + sizes[l + 1];
    }
    param_offset_ = store->reserve(count);
    param_count_ = count;
    // layer by layer: W (out x in), then b (out)
    int offset = param_offset_;
    for (size_t l = 0; l + 1 < sizes.size(); ++l) {
        MlpLayer layer;
        layer.in = sizes[l];
        layer.out = sizes[l + 1];
        layer.weight = offset;
        layer.bias = offset + layer.out * layer.in;
        offset = layer.bias + layer.out;
        layers_.push_back(layer);
    }
}

int Mlp::max_width() const {
    int width = 0;
    for (const MlpLayer& layer : layers_) width = layer.out > width ? layer.out : width;
    return width;
}

void Mlp::init_default(float* params, Rng* rng) const {
    for (const MlpLayer& layer : layers_)
        init_linear_default(params + layer.weight, params + layer.bias, layer.in, layer.out, rng);
}

const float* Mlp::forward(const float* params, const float* x, int B, MlpTape* tape) const {
    assert(tape->in_dim_ == in_dim() && tape->layer_count_ == layer_count());
    assert(B >= 0 && B <= tape->max_batch_);
    tape->batch_ = B;
    float* input = tape->at(tape->input_);
    std::memcpy(input, x, size_t(B) * size_t(in_dim()) * sizeof(float));
    // each layer: z = x W^T + b into the pre-activation (or straight into the output when the
    // backward needs only the output), then the activation
    const float* layer_in = input;
    for (int l = 0; l < layer_count(); ++l) {
        const MlpLayer& layer = layers_[size_t(l)];
        const Activation act = activation(l);
        float* y = tape->out(l);
        float* z = activation_needs_input(act) ? tape->at(tape->pre_[size_t(l)]) : y;
        linear_forward(layer_in, params + layer.weight, params + layer.bias, B, layer.in,
                       layer.out, z);
        activation_forward(act, z, y, B * layer.out);
        layer_in = y;
    }
    return tape->output();
}

void Mlp::backward(const float* params, float* grads, MlpTape* tape, const float* dy,
                   float* dx) const {
    assert(tape->in_dim_ == in_dim() && tape->layer_count_ == layer_count());
    const int B = tape->batch_;
    // the gradient flows down through the two scratch buffers: the activation backward turns
    // d(output) into d(pre-activation) in place, the linear backward writes d(input) into the
    // other buffer (or into dx below the first layer)
    float* cur = tape->at(tape->grad_a_);
    float* next = tape->at(tape->grad_b_);
    const float* grad_out = dy;
    for (int l = layer_count() - 1; l >= 0; --l) {
        const MlpLayer& layer = layers_[size_t(l)];
        const Activation act = activation(l);
        const float* grad_pre = grad_out;
        if (act != Activation::none) {
            const float* pre =
                activation_needs_input(act) ? tape->at(tape->pre_[size_t(l)]) : nullptr;
            activation_backward(act, pre, tape->out(l), grad_out, cur, B * layer.out);
            grad_pre = cur;
        }
        const float* layer_in = l == 0 ? tape->at(tape->input_) : tape->out(l - 1);
        float* grad_in = l == 0 ? dx : next;
        float* dW = grads ? grads + layer.weight : nullptr;
        float* db = grads ? grads + layer.bias : nullptr;
        linear_backward(grad_pre, layer_in, params + layer.weight, B, layer.in, layer.out,
                        grad_in, dW, db);
        // the next layer down works in place on the gradient just written
        grad_out = next;
        float* swap = cur;
        cur = next;
        next = swap;
    }
}

MlpTape::MlpTape(const Mlp& net, int max_batch)
    : max_batch_(max_batch), in_dim_(net.in_dim()), layer_count_(net.layer_count()) {
    assert(max_batch > 0);
    const size_t rows = size_t(max_batch);
    size_t total = 0;
    input_ = total;
    total += rows * size_t(net.in_dim());
    for (int l = 0; l < net.layer_count(); ++l) {
        const size_t n = rows * size_t(net.layer(l).out);
        out_.push_back(total);
        total += n;
        if (activation_needs_input(net.activation(l))) {
            pre_.push_back(total);
            total += n;
        } else {
            pre_.push_back(0);
        }
    }
    grad_a_ = total;
    total += rows * size_t(net.max_width());
    grad_b_ = total;
    total += rows * size_t(net.max_width());
    buffer_.assign(total, 0.0f);
}
