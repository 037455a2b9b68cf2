// Adam over a ParamStore, with torch.optim.Adam semantics (not AdamW): bias-corrected moments,
// and optional L2 weight decay added to the gradient before the moments.
//
//   Adam opt(critic.size(), AdamConfig{1e-3, 0.9, 0.999, 1e-8, 1e-4});
//   critic.zero_grad(); ...backward...; opt.step(&critic);
//
// Per step t (from 1), for every parameter p with gradient g:
//   g += weight_decay p;  m = beta1 m + (1 - beta1) g;  v = beta2 v + (1 - beta2) g^2;
//   p -= (lr / (1 - beta1^t)) m / (sqrt(v) / sqrt(1 - beta2^t) + eps)
// The scalar factors are computed in double and rounded to float once, as torch does.
// The state (step_count, m, v) is public for checkpointing. Large stores are updated in two
// halves on two threads when the caller has them (nn/two_tasks.h), with the same bits.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/tensor_file.h"

#include "nn/params.h"

struct AdamConfig {
    double lr = 1e-3;
    double beta1 = 0.9;
    double beta2 = 0.999;
    double eps = 1e-8;
    double weight_decay = 0.0;
};

struct Adam {
    AdamConfig config;
    int64_t step_count = 0;   // steps taken
    std::vector<float> m;     // (param_count) first moment
    std::vector<float> v;     // (param_count) second moment

    Adam() = default;
    Adam(int param_count, const AdamConfig& cfg);

    // one update of store's values from its gradients; store->size() must equal m.size()
    void step(ParamStore* store);
    // the same, and target = (1 - tau) target + tau store with the new values, in the same pass
    // over the parameters (the bits of step, then polyak_update)
    void step(ParamStore* store, float tau, ParamStore* target);

    // One step taken range by range, each range right after its gradients are complete (while
    // they are in cache): begin_step() once, then update_range on disjoint ranges that together
    // cover the store, in any order, from any threads. With target, the polyak update of that
    // range as in step(store, tau, target). The result is that of step.
    void begin_step();
    void update_range(ParamStore* store, int offset, int count, float tau, ParamStore* target);
};

// checkpoint entries under prefix: <prefix>/m, <prefix>/v f32 (param_count), <prefix>/step i64 (1)
void adam_save(const Adam& adam, const std::string& prefix, TensorFileWriter* writer);
// reads them into *adam (already sized for its store); false with *error set on a missing or
// mismatched entry or a negative step count
bool adam_load(const TensorFile& file, const std::string& prefix, Adam* adam, std::string* error);
