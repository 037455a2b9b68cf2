#include "nn/mlp.h"

#include <cassert>
#include <cstring>

#include "core/gemm.h"
#include "nn/init.h"
#include "nn/two_tasks.h"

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

namespace {

// dst (cols x ldd) = transpose of src (rows x lds), in 8 x 8 blocks so that both sides are read
// and written a cache line at a time
void transpose(const float* src, int lds, int rows, int cols, float* dst, int ldd) {
    constexpr int kBlock = 8;
    for (int i0 = 0; i0 < rows; i0 += kBlock) {
        const int i1 = i0 + kBlock < rows ? i0 + kBlock : rows;
        for (int j0 = 0; j0 < cols; j0 += kBlock) {
            const int j1 = j0 + kBlock < cols ? j0 + kBlock : cols;
            for (int j = j0; j < j1; ++j)
                for (int i = i0; i < i1; ++i) dst[size_t(j) * ldd + i] = src[size_t(i) * lds + j];
        }
    }
}

// the epilogue of a layer's product: its bias (per output unit), and the ReLU when it is the
// activation
GemmEpilogue bias_epilogue(const float* bias, Activation act, bool per_row) {
    GemmEpilogue e;
    (per_row ? e.row_bias : e.col_bias) = bias;
    e.relu = act == Activation::relu;
    return e;
}

// the epilogue of an input-gradient product below a layer with activation act: the ReLU
// backward as a gate on that layer's output y, Mish's as a scale by its kept slope (both with
// stride ld)
GemmEpilogue activation_backward_epilogue(Activation act, const float* y, const float* slope, int ld) {
    GemmEpilogue e;
    if (act == Activation::relu) {
        e.gate = y;
        e.ld_gate = ld;
    }
    if (act == Activation::mish) {
        e.scale = slope;
        e.ld_scale = ld;
    }
    return e;
}

// y (n) = f(z (n)), z replaced by f'(z) when keep_slopes and the backward needs it
void activate(Activation act, float* z, float* y, int n, bool keep_slopes) {
    if (keep_slopes)
        activation_forward_keep_slope(act, z, y, n);
    else
        activation_forward(act, z, y, n);
}

// an activation pass over at least this many elements (units x batch) runs on two threads when
// the caller has them, in two ranges of units (a Mish pass over 300 x 128 takes about 28 us)
constexpr size_t kActivationTwoThreadsFrom = 1 << 14;

// whether an activation's forward still needs its own pass after the product
bool forward_needs_pass(Activation act) { return act != Activation::none && act != Activation::relu; }
// whether its backward below a product still needs its own pass (the others are epilogues)
bool backward_needs_pass(Activation act) { return act == Activation::tanh; }

}  // namespace

const float* Mlp::slope(const MlpTape* tape, int l) const {
    return activation_keeps_slope(activation(l)) ? tape->at(tape->slope_[size_t(l)]) : nullptr;
}

const float* Mlp::forward(const float* params, const float* x, int B, MlpTape* tape) const {
    return forward_any(params, x, B, tape, true);
}

const float* Mlp::infer(const float* params, const float* x, int B, MlpTape* tape) const {
    return forward_any(params, x, B, tape, false);
}

const float* Mlp::forward_any(const float* params, const float* x, int B, MlpTape* tape,
                              bool keep_slopes) const {
    assert(tape->in_dim_ == in_dim() && tape->layer_count_ == layer_count());
    assert(B >= 0 && B <= tape->max_batch_);
    tape->batch_ = B;
    tape->columns_ = B >= tape->columns_from_;
    tape->slopes_kept_ = keep_slopes;
    return tape->columns_ ? forward_columns(params, x, B, tape, keep_slopes)
                          : forward_rows(params, x, B, tape, keep_slopes);
}

const float* Mlp::forward_rows(const float* params, const float* x, int B, MlpTape* tape,
                               bool keep_slopes) const {
    float* input = tape->at(tape->input_);
    std::memcpy(input, x, size_t(B) * size_t(in_dim()) * sizeof(float));
    // each layer: z (B x out) = x W^T + b (and the ReLU) into the slope's place (or straight
    // into the output when the backward needs only the output), then any other activation,
    // which for Mish leaves its slope in z
    const float* layer_in = input;
    for (int l = 0; l < layer_count(); ++l) {
        const MlpLayer& layer = layers_[size_t(l)];
        const Activation act = activation(l);
        float* y = tape->out(l);
        float* z = activation_keeps_slope(act) ? tape->at(tape->slope_[size_t(l)]) : y;
        gemm_nt(B, layer.out, layer.in, layer_in, layer.in, params + layer.weight, layer.in, z,
                layer.out, false, bias_epilogue(params + layer.bias, act, false));
        if (forward_needs_pass(act)) activate(act, z, y, B * layer.out, keep_slopes);
        layer_in = y;
    }
    return tape->output();
}

const float* Mlp::forward_columns(const float* params, const float* x, int B, MlpTape* tape,
                                  bool keep_slopes) const {
    const int ld = tape->ld_;
    float* input = tape->at(tape->input_);
    transpose(x, in_dim(), B, in_dim(), input, ld);
    // each layer: z^T (out x B) = W x^T + b (and the ReLU), then any other activation row by row
    const float* layer_in = input;
    for (int l = 0; l < layer_count(); ++l) {
        const MlpLayer& layer = layers_[size_t(l)];
        const Activation act = activation(l);
        float* y = tape->out(l);
        float* z = activation_keeps_slope(act) ? tape->at(tape->slope_[size_t(l)]) : y;
        gemm_nn(layer.out, B, layer.in, params + layer.weight, layer.in, layer_in, ld, z, ld, false,
                bias_epilogue(params + layer.bias, act, true));
        if (forward_needs_pass(act))
            run_in_two_parts(layer.out, 1, size_t(layer.out) * size_t(B) >= kActivationTwoThreadsFrom,
                             [&](int first, int count) {
                                 for (int o = first; o < first + count; ++o)
                                     activate(act, z + size_t(o) * ld, y + size_t(o) * ld, B, keep_slopes);
                             });
        layer_in = y;
    }
    float* output = tape->at(tape->output_);
    transpose(layer_in, ld, out_dim(), B, output, out_dim());
    return output;
}

void Mlp::backward(const float* params, float* grads, MlpTape* tape, const float* dy, float* dx,
                   const MlpBackwardOptions& options) const {
    assert(tape->in_dim_ == in_dim() && tape->layer_count_ == layer_count());
    assert(tape->slopes_kept_);   // recorded by forward, not infer
    const int dx_end = options.dx_end < 0 ? in_dim() : options.dx_end;
    assert(options.dx_begin >= 0 && options.dx_begin <= dx_end && dx_end <= in_dim());
    const bool overwrite = options.overwrite_grads;
    if (tape->columns_)
        backward_columns(params, grads, tape, dy, dx, overwrite, options.dx_begin, dx_end);
    else
        backward_rows(params, grads, tape, dy, dx, overwrite, options.dx_begin, dx_end);
}

void Mlp::backward_rows(const float* params, float* grads, MlpTape* tape, const float* dy,
                        float* dx, bool overwrite, int dx_begin, int dx_end) const {
    const int B = tape->batch_;
    const float* ones = tape->at(tape->ones_);
    // the gradient flows down through the two scratch buffers (B x width): the output
    // activation's backward turns dy into d(pre-activation); below, each input-gradient product
    // applies the ReLU and Mish backward in its epilogue (tanh's in a pass after it, from its
    // output alone)
    float* cur = tape->at(tape->grad_a_);
    float* next = tape->at(tape->grad_b_);
    const float* grad_pre = dy;
    const int top = layer_count() - 1;
    if (activation(top) != Activation::none) {
        const Activation act = activation(top);
        activation_backward(act, slope(tape, top), tape->out(top), dy, cur, B * out_dim());
        grad_pre = cur;
    }
    for (int l = top; l >= 0; --l) {
        const MlpLayer& layer = layers_[size_t(l)];
        const float* W = params + layer.weight;
        const float* layer_in = l == 0 ? tape->at(tape->input_) : tape->out(l - 1);
        if (grads) {
            // dW (out x in) [+]= dz^T x;  db (1 x out) [+]= 1^T dz
            gemm_tn(layer.out, layer.in, B, grad_pre, layer.out, layer_in, layer.in,
                    grads + layer.weight, layer.in, !overwrite);
            gemm_nn(1, layer.out, B, ones, B, grad_pre, layer.out, grads + layer.bias, layer.out,
                    !overwrite);
        }
        if (l > 0) {
            // d(pre-activation) of the layer below (B x in) = dz W, through its activation
            const Activation below = activation(l - 1);
            gemm_nn(B, layer.in, layer.out, grad_pre, layer.out, W, layer.in, next, layer.in, false,
                    activation_backward_epilogue(below, layer_in, slope(tape, l - 1), layer.in));
            if (backward_needs_pass(below))
                activation_backward(below, nullptr, layer_in, next, next, B * layer.in);
            grad_pre = next;
            float* swap = cur;
            cur = next;
            next = swap;
        } else if (dx) {
            const int cols = dx_end - dx_begin;
            gemm_nn(B, cols, layer.out, grad_pre, layer.out, W + dx_begin, layer.in, dx, cols, false);
        }
    }
}

void Mlp::backward_columns(const float* params, float* grads, MlpTape* tape, const float* dy,
                           float* dx, bool overwrite, int dx_begin, int dx_end) const {
    const int B = tape->batch_, ld = tape->ld_;
    const float* ones = tape->at(tape->ones_);
    // as backward_rows with every gradient transposed, (width x ld): dy comes in row-major
    float* cur = tape->at(tape->grad_a_);
    float* next = tape->at(tape->grad_b_);
    const int top = layer_count() - 1;
    transpose(dy, out_dim(), B, out_dim(), cur, ld);
    if (activation(top) != Activation::none) {
        const Activation act = activation(top);
        const float* d = slope(tape, top);
        const float* y = tape->out(top);
        for (int o = 0; o < out_dim(); ++o) {
            const size_t row = size_t(o) * ld;
            activation_backward(act, d ? d + row : nullptr, y + row, cur + row, cur + row, B);
        }
    }
    for (int l = top; l >= 0; --l) {
        const MlpLayer& layer = layers_[size_t(l)];
        const float* W = params + layer.weight;
        const float* layer_in = l == 0 ? tape->at(tape->input_) : tape->out(l - 1);
        // the layer's parameter gradients and the gradient below it are independent products,
        // run on two threads when the caller has them: the weight gradient (with the packing of
        // its transposed operand) on one, the input and bias gradients on the other
        auto weight_gradient = [&] {
            // dW (out x in) [+]= dz^T (x^T)^T
            gemm_nt(layer.out, layer.in, B, cur, ld, layer_in, ld, grads + layer.weight, layer.in,
                    !overwrite);
        };
        auto bias_gradient = [&] {
            // db (out x 1) [+]= dz^T 1
            gemm_nn(layer.out, 1, B, cur, ld, ones, 1, grads + layer.bias, 1, !overwrite);
        };
        auto input_gradient = [&] {
            if (l > 0) {
                // d(pre-activation)^T of the layer below (in x B) = W^T dz^T, through its activation
                const Activation below = activation(l - 1);
                gemm_tn(layer.in, B, layer.out, W, layer.in, cur, ld, next, ld, false,
                        activation_backward_epilogue(below, layer_in, slope(tape, l - 1), ld));
                if (backward_needs_pass(below))
                    for (int i = 0; i < layer.in; ++i) {
                        const size_t row = size_t(i) * ld;
                        activation_backward(below, nullptr, layer_in + row, next + row, next + row, B);
                    }
            } else if (dx) {
                // the chosen input columns: rows [dx_begin, dx_end) of dx^T, then row-major
                const int cols = dx_end - dx_begin;
                gemm_tn(cols, B, layer.out, W + dx_begin, layer.in, cur, ld, next, ld, false);
                transpose(next, ld, cols, B, dx, cols);
            }
        };
        if (grads && (l > 0 || dx)) {
            run_two_tasks([&](int task) {
                if (task == 0) {
                    weight_gradient();
                } else {
                    input_gradient();
                    bias_gradient();
                }
            });
        } else {
            if (grads) {
                weight_gradient();
                bias_gradient();
            }
            input_gradient();
        }
        float* swap = cur;
        cur = next;
        next = swap;
    }
}

MlpTape::MlpTape(const Mlp& net, int max_batch, int columns_from)
    : max_batch_(max_batch), columns_from_(columns_from), ld_(spread_row_stride(max_batch)),
      in_dim_(net.in_dim()), layer_count_(net.layer_count()) {
    assert(max_batch > 0);
    // an array of width w: (max_batch x w) row-major or (w x ld) feature-major, from a cache line
    const size_t rows = size_t(ld_);
    size_t total = 0;
    auto place = [&](int width) {
        const size_t at = total;
        total += round_up_to_line(rows * size_t(width));
        return at;
    };
    input_ = place(net.in_dim());
    for (int l = 0; l < net.layer_count(); ++l) {
        out_.push_back(place(net.layer(l).out));
        slope_.push_back(activation_keeps_slope(net.activation(l)) ? place(net.layer(l).out) : 0);
    }
    output_ = place(net.out_dim());
    ones_ = place(1);
    const int scratch = net.in_dim() > net.max_width() ? net.in_dim() : net.max_width();
    grad_a_ = place(scratch);
    grad_b_ = place(scratch);
    buffer_.assign(total, 0.0f);
    for (int b = 0; b < max_batch; ++b) buffer_[ones_ + size_t(b)] = 1.0f;
}
