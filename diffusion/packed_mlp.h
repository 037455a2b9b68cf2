// PackedMlp: a forward-only copy of an Mlp's parameters for acting, each layer's weights
// transposed once (diffusion/packed_linear.h), every row of them on whole cache lines, with the
// activations between them. A batch-1 forward then reads each weight once, in order, without
// loads that straddle two lines, and allocates nothing; its output has the bits of Mlp::forward
// on the same parameters (per row, at any batch size).
//
// The copy is taken by pack() and kept until the next pack(): after the parameters change
// (an optimiser step, a load), pack again.
//
//   PackedMlp act(actor, 1);                       // sized once for batch 1
//   act.pack(params.values());                     // after every change of the parameters
//   const float* a = act.forward(x, 1);            // (1 x out), same bits as actor.forward
#pragma once
#include <cstddef>
#include <vector>

#include "nn/activation.h"
#include "nn/mlp.h"

class PackedMlp {
public:
    PackedMlp() = default;
    // the layers of net, buffers for up to max_batch rows (>= 1)
    PackedMlp(const Mlp& net, int max_batch);

    int in_dim() const { return layers_.front().in; }
    int out_dim() const { return layers_.back().out; }
    int max_batch() const { return max_batch_; }

    // copies the network's parameters out of params (the store's values), weights transposed
    void pack(const float* params);
    // y (B x out) for x (B x in), 1 <= B <= max_batch, on the packed copy; returns an internal
    // buffer valid until the next forward
    const float* forward(const float* x, int B);

private:
    struct Layer {
        int in = 0, out = 0;
        int weight = 0, bias = 0;   // offsets of W (out x in) and b (out) in the store
        int ld = 0;                 // out rounded up to whole cache lines (16 floats)
        size_t packed = 0;          // offset of W^T (in x ld), then b (out), from the first line
        Activation act = Activation::none;
    };
    std::vector<Layer> layers_;
    int max_batch_ = 0;
    std::vector<float> weights_;   // every layer's W^T and b, each starting a cache line
    size_t first_line_ = 0;        // where the first line of weights_ starts, set by pack() (a
                                   // copy keeps the values at the same index, so it stays
                                   // correct, though maybe off the lines until its next pack)
    std::vector<float> pre_;       // (max_batch x max width) a layer's output before its activation
    std::vector<float> post_;      // (max_batch x max width) after it
};
