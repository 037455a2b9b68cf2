// ParamStore: all parameters of a network (or of several networks trained together) in one
// contiguous float buffer, with a gradient buffer of the same layout, and the flat loops over it.
//
// Layers reserve their ranges once at setup and keep the offsets, so a copy of a store (a target
// network, an EMA copy) has the same layout and every network object can run on any copy:
//
//   ParamStore critic;                       // twin critics trained by one optimizer
//   Mlp q1({40, 300, 300, 1}, Activation::relu, Activation::none, &critic);
//   Mlp q2({40, 300, 300, 1}, Activation::relu, Activation::none, &critic);
//   ParamStore critic_target = critic;       // same layout, same values
//   ...
//   critic.zero_grad(); (backward passes add into critic.grads()); clip_grad_norm(&critic, 1.0f);
//   polyak_update(critic, 0.005f, &critic_target);
#pragma once
#include <vector>

class ParamStore {
public:
    // reserve count more parameters (values and gradients zero); returns their offset.
    // Setup only: it may reallocate, so hold offsets, never pointers, across reserve calls.
    int reserve(int count);

    int size() const { return int(values_.size()); }
    float* values() { return values_.data(); }               // (size)
    const float* values() const { return values_.data(); }
    float* grads() { return grads_.data(); }                 // (size), same layout as values
    const float* grads() const { return grads_.data(); }

    void zero_grad();

private:
    std::vector<float> values_;
    std::vector<float> grads_;
};

// target values = source values (gradients untouched); false, changing nothing, if sizes differ
bool copy_values(const ParamStore& source, ParamStore* target);

// target = (1 - tau) target + tau source, elementwise over the values (an EMA with decay d is
// tau = 1 - d); false, changing nothing, if sizes differ
bool polyak_update(const ParamStore& source, float tau, ParamStore* target);

// L2 norm of all gradients, accumulated in double (in eight interleaved partial sums)
double grad_norm(const ParamStore& store);

// L2 norm of (gradients - reference), reference (size) in the gradients' layout, in double:
// the size of what was added to the gradients since reference was copied from them
double grad_distance(const ParamStore& store, const float* reference);

// torch.nn.utils.clip_grad_norm_ over the whole store: with norm = grad_norm(store), the
// gradients are scaled by max_norm / (norm + 1e-6) when that factor is below 1. Returns norm
// (before clipping).
double clip_grad_norm(ParamStore* store, float max_norm);
