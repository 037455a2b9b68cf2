// Mlp: a stack of Linear layers, an activation after each hidden layer and an optional one after
// the output, with hand-written forward and backward passes.
//
// The network object only describes the layers and where their parameters sit in a ParamStore
// (reserved by the constructor), so it runs on any copy of that store (target, EMA). Activations
// of one forward call are kept in a caller-owned MlpTape, sized once for a maximum batch; calls
// that must all be backpropagated (a diffusion chain) each use their own tape.
//
//   ParamStore params;
//   Mlp actor({32, 300, 300, 8}, Activation::relu, Activation::tanh, &params);
//   Rng rng(1);
//   actor.init_default(params.values(), &rng);
//   MlpTape tape(actor, 128);
//   const float* a = actor.forward(params.values(), x, 128, &tape);    // (128 x 8)
//   params.zero_grad();
//   actor.backward(params.values(), params.grads(), &tape, da, nullptr);
//   // through a critic, input gradient only: critic.backward(p, nullptr, &tape, dq, dxa)
#pragma once
#include <cstddef>
#include <vector>

#include "core/rng.h"
#include "nn/activation.h"
#include "nn/params.h"

// one Linear layer of an Mlp: W (out x in) at offset weight, b (out) at offset bias
struct MlpLayer {
    int in = 0;
    int out = 0;
    int weight = 0;
    int bias = 0;
};

class MlpTape;

class Mlp {
public:
    Mlp() = default;
    // sizes = {in, hidden..., out}: at least two entries, all positive. Reserves the
    // parameters in store, layer by layer (W then b), in one contiguous range.
    Mlp(const std::vector<int>& sizes, Activation hidden, Activation output, ParamStore* store);

    int in_dim() const { return sizes_.front(); }
    int out_dim() const { return sizes_.back(); }
    int layer_count() const { return int(layers_.size()); }
    const std::vector<int>& sizes() const { return sizes_; }
    const MlpLayer& layer(int l) const { return layers_[size_t(l)]; }
    Activation hidden_activation() const { return hidden_; }
    Activation output_activation() const { return output_; }
    // the activation after layer l
    Activation activation(int l) const { return l + 1 == layer_count() ? output_ : hidden_; }
    // widest layer output: the tape's gradient buffers are this wide
    int max_width() const;
    // the range of the store holding this network's parameters
    int param_offset() const { return param_offset_; }
    int param_count() const { return param_count_; }

    // PyTorch default Linear init of every layer (nn/init.h), layer by layer; params is the
    // store's values
    void init_default(float* params, Rng* rng) const;

    // y (B x out) for x (B x in), B <= tape->max_batch(); params is the store's values. x is
    // copied into the tape, which keeps every activation for backward. Returns the tape's output.
    const float* forward(const float* params, const float* x, int B, MlpTape* tape) const;

    // backward of the forward recorded in tape, from dy (B x out):
    //   grads (the store's gradients): parameter gradients added (+=), skipped when null
    //   dx (B x in): input gradient written, skipped when null
    // Uses the tape's gradient buffers; the recorded activations stay valid.
    void backward(const float* params, float* grads, MlpTape* tape, const float* dy,
                  float* dx) const;

private:
    std::vector<int> sizes_;
    std::vector<MlpLayer> layers_;
    Activation hidden_ = Activation::relu;
    Activation output_ = Activation::none;
    int param_offset_ = 0;
    int param_count_ = 0;
};

// The activations of one Mlp forward call and the scratch of its backward, sized once for
// max_batch rows of that network (copyable: it holds offsets, not pointers).
class MlpTape {
public:
    MlpTape() = default;
    MlpTape(const Mlp& net, int max_batch);

    int max_batch() const { return max_batch_; }
    int batch() const { return batch_; }                 // rows of the last forward
    const float* output() const { return out(layer_count_ - 1); }   // (batch x out)

private:
    friend class Mlp;
    float* at(size_t offset) { return buffer_.data() + offset; }
    const float* at(size_t offset) const { return buffer_.data() + offset; }
    float* out(int l) { return at(out_[size_t(l)]); }
    const float* out(int l) const { return at(out_[size_t(l)]); }

    int max_batch_ = 0;
    int batch_ = 0;
    int in_dim_ = 0;
    int layer_count_ = 0;
    std::vector<float> buffer_;    // every array below, at its offset
    size_t input_ = 0;             // (max_batch x in) copy of the input
    std::vector<size_t> out_;      // per layer: (max_batch x out_l) output after activation
    std::vector<size_t> pre_;      // per layer: (max_batch x out_l) pre-activation, kept only
                                   // when the activation's backward needs it (Mish)
    size_t grad_a_ = 0;            // (max_batch x max_width) backward scratch
    size_t grad_b_ = 0;            // (max_batch x max_width) backward scratch
};
