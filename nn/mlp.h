// Mlp: a stack of Linear layers, an activation after each hidden layer and an optional one after
// the output, with hand-written forward and backward passes.
//
// The network object only describes the layers and where their parameters sit in a ParamStore
// (reserved by the constructor), so it runs on any copy of that store (target, EMA). Activations
// of one forward call are kept in a caller-owned MlpTape, sized once for a maximum batch; calls
// that must all be backpropagated (a diffusion chain) each use their own tape.
//
// Layout: a batch of at least the tape's columns_from rows is run feature-major inside the tape
// (each activation stored as (width x ld), one row per unit, the batch along the row), so every
// product reads its operands in place: forward y^T = W x^T + b is gemm_nn with W as it is stored
// (no transposing pack) and the batch filling whole column panels, the input gradient is gemm_tn,
// the weight gradient gemm_nt. Smaller batches (acting, one row) run row-major, y = x W^T + b by
// gemm_nt. Inputs, outputs and their gradients are row-major (B x width) either way. Both layouts
// compute every element as the same chain of multiply-adds in the same order (core/gemm.h), so
// they give the same bits; the bias, ReLU and ReLU backward happen in the products' epilogues.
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
//   // gradients written instead of added (no zero_grad), and only input columns [32, 40):
//   critic.backward(p, grads, &tape, dq, da, MlpBackwardOptions{true, 32, 40});
#pragma once
#include <cstddef>
#include <vector>

#include "core/rng.h"
#include "nn/activation.h"
#include "nn/cache_aligned.h"
#include "nn/params.h"

// batches of at least this many rows run feature-major (the default of MlpTape)
constexpr int kMlpColumnsFrom = 16;

// one Linear layer of an Mlp: W (out x in) at offset weight, b (out) at offset bias
struct MlpLayer {
    int in = 0;
    int out = 0;
    int weight = 0;
    int bias = 0;
};

class MlpTape;

// how Mlp::backward writes its results
struct MlpBackwardOptions {
    bool overwrite_grads = false;   // write the parameter gradients instead of adding to them
    int dx_begin = 0;               // dx holds the gradient of input columns [dx_begin, dx_end)
    int dx_end = -1;                // (-1: up to the last input)
};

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
    // forward for a tape that will not be backpropagated: the same output, without keeping the
    // activations' slopes (Mish's costs the forward a few multiplies and a store per element)
    const float* infer(const float* params, const float* x, int B, MlpTape* tape) const;

    // backward of the forward recorded in tape, from dy (B x out):
    //   grads (the store's gradients): parameter gradients added (+=), or written with
    //     options.overwrite_grads; skipped when null
    //   dx (B x (dx_end - dx_begin)): input gradient of the chosen input columns written,
    //     skipped when null
    // Uses the tape's gradient buffers; the recorded activations stay valid. The bias gradient
    // is the batch's sum (from zero, in row order) added to grads, like the weights'.
    void backward(const float* params, float* grads, MlpTape* tape, const float* dy, float* dx,
                  const MlpBackwardOptions& options = {}) const;

private:
    // layer l's activation slope on the tape when its backward needs it (Mish), else null
    const float* slope(const MlpTape* tape, int l) const;
    const float* forward_any(const float* params, const float* x, int B, MlpTape* tape,
                             bool keep_slopes) const;
    const float* forward_rows(const float* params, const float* x, int B, MlpTape* tape,
                              bool keep_slopes) const;
    const float* forward_columns(const float* params, const float* x, int B, MlpTape* tape,
                                 bool keep_slopes) const;
    void backward_rows(const float* params, float* grads, MlpTape* tape, const float* dy, float* dx,
                       bool overwrite, int dx_begin, int dx_end) const;
    void backward_columns(const float* params, float* grads, MlpTape* tape, const float* dy,
                          float* dx, bool overwrite, int dx_begin, int dx_end) const;

    std::vector<int> sizes_;
    std::vector<MlpLayer> layers_;
    Activation hidden_ = Activation::relu;
    Activation output_ = Activation::none;
    int param_offset_ = 0;
    int param_count_ = 0;
};

// The activations of one Mlp forward call and the scratch of its backward, sized once for
// max_batch rows of that network (copyable: it holds offsets, not pointers). Forwards of at
// least columns_from rows keep the activations feature-major (see Mlp), smaller ones row-major.
class MlpTape {
public:
    MlpTape() = default;
    MlpTape(const Mlp& net, int max_batch, int columns_from = kMlpColumnsFrom);

    int max_batch() const { return max_batch_; }
    int batch() const { return batch_; }                 // rows of the last forward
    bool columns() const { return columns_; }           // whether it ran feature-major
    // (batch x out) the output of the last forward
    const float* output() const { return columns_ ? at(output_) : out(layer_count_ - 1); }

private:
    friend class Mlp;
    float* at(size_t offset) { return buffer_.data() + offset; }
    const float* at(size_t offset) const { return buffer_.data() + offset; }
    float* out(int l) { return at(out_[size_t(l)]); }
    const float* out(int l) const { return at(out_[size_t(l)]); }

    int max_batch_ = 0;
    int columns_from_ = kMlpColumnsFrom;
    int ld_ = 0;                   // row stride of the feature-major arrays: >= max_batch, an odd
                                   // number of cache lines (nn/cache_aligned.h)
    int batch_ = 0;
    bool columns_ = false;
    bool slopes_kept_ = false;     // whether the last forward can be backpropagated
    int in_dim_ = 0;
    int layer_count_ = 0;
    // every array below at its offset, each starting on a cache line; an array of width w holds
    // (batch x w) row-major or (w x ld) feature-major
    CacheAlignedFloats buffer_;
    size_t input_ = 0;             // copy of the input (width in)
    std::vector<size_t> out_;      // per layer: output after activation (width out_l)
    std::vector<size_t> slope_;    // per layer (width out_l): the pre-activation, then the
                                   // activation's slope there; only when its backward needs it
                                   // (Mish)
    size_t output_ = 0;            // (max_batch x out) the output of a feature-major forward,
                                   // row-major
    size_t ones_ = 0;              // (max_batch) ones: bias gradients as products
    size_t grad_a_ = 0;            // backward scratch, width max(in, max_width)
    size_t grad_b_ = 0;            // backward scratch, width max(in, max_width)
};
