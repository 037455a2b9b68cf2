#include "diffusion/policy.h"

#include <cstdio>
#include <cstring>
#include <new>
#include <string>
#include <vector>

#include "core/rng.h"
#include "core/tensor_file.h"
#include "diffusion/ddpm_sampler.h"
#include "diffusion/denoiser.h"
#include "diffusion/denoiser_file.h"
#include "diffusion/packed_mlp.h"
#include "diffusion/vp_schedule.h"
#include "gp/sgpr_posterior.h"
#include "nn/mlp.h"
#include "nn/mlp_file.h"
#include "nn/params.h"

struct HidiPolicy {
    // shape
    int S = 0, goal_dim = 0, G = 0, A = 0, c = 1;
    bool relative = true;
    int64_t high_kind = kHighTd3, selection = kSelectNone;
    bool gp_fitted = false;
    float epsilon = 0.0f;
    std::vector<int> goal_index;            // (G) relative subgoals, else empty
    std::vector<int> zeroed_index;          // controller input
    std::vector<int> manager_zeroed_index;  // manager input
    std::vector<float> action_bound;        // (A)
    std::vector<float> subgoal_bound;       // (G)
    // the networks, packed at load (their parameter stores are dropped after packing)
    PackedMlp low;                          // (1) the controller
    PackedMlp high_mlp;                     // (1) the TD3 high level
    DdpmSampler sampler;                    // (1) the diffusion high level, prepared
    // GP selection
    SgprPosterior gp;
    SgprQueryWorkspace gp_ws;
    // episode state
    Rng rng{0};
    int t = 0;
    std::vector<float> subgoal, carried;    // (G)
    std::vector<float> ag_prev, ag_now;     // (G)
    std::vector<float> low_in;              // (S + G)
    std::vector<float> high_in;             // (S + goal_dim)
    std::vector<float> unit;                // (G) the actor's output in [-1, 1]
    std::vector<double> gp_x;               // (S + goal_dim)
    std::vector<double> gp_mean;            // (G)
};

namespace {

bool fail(std::string* error, const std::string& message) {
    *error = message;
    return false;
}

// a rank-1 i64 entry of any length into *out
bool read_i64_vector(const TensorFile& file, const std::string& name, std::vector<int64_t>* out,
                     std::string* error) {
    const TensorEntry* e = file.find(name);
    if (!e) return fail(error, "missing entry '" + name + "'");
    if (e->dtype != DType::i64 || e->shape.size() != 1) return fail(error, name + ": expected a rank-1 i64 tensor");
    out->resize(size_t(e->shape[0]));
    if (!out->empty()) return file.read_i64(name, out->data(), {e->shape[0]}, error);
    return true;
}

bool to_activation(const std::string& name, Activation* a) {
    for (Activation c : {Activation::none, Activation::relu, Activation::tanh, Activation::mish})
        if (name == activation_name(c)) return *a = c, true;
    return false;
}

// an Mlp shaped as the entries under prefix say (in and out checked), its weights imported and
// packed for batch 1
bool load_mlp(const TensorFile& file, const std::string& prefix, int in, int out, PackedMlp* packed,
              std::string* error) {
    std::vector<int64_t> sizes;
    if (!read_i64_vector(file, prefix + "/sizes", &sizes, error)) return false;
    if (sizes.size() < 2 || sizes.front() != in || sizes.back() != out)
        return fail(error, prefix + "/sizes: expected " + std::to_string(in) + " inputs and " +
                               std::to_string(out) + " outputs");
    std::vector<int> layer_sizes;
    for (int64_t s : sizes) {
        if (s < 1 || s > (1 << 20)) return fail(error, prefix + "/sizes: bad layer size " + std::to_string(s));
        layer_sizes.push_back(int(s));
    }
    Activation act[2];
    const char* names[2] = {"/hidden_activation", "/output_activation"};
    for (int k = 0; k < 2; ++k) {
        const TensorEntry* e = file.find(prefix + names[k]);
        if (!e || !to_activation(std::string(e->bytes.begin(), e->bytes.end()), &act[k]))
            return fail(error, prefix + names[k] + ": missing or unknown activation");
    }
    ParamStore params;
    const Mlp net(layer_sizes, act[0], act[1], &params);
    if (!mlp_import(net, file, prefix, params.values(), error)) return false;
    *packed = PackedMlp(net, 1);
    packed->pack(params.values());
    return true;
}

// indices (n) from an i64 list, each in [0, limit)
bool take_indices(const std::vector<int64_t>& from, size_t begin, size_t n, int limit, const char* what,
                  std::vector<int>* out, std::string* error) {
    if (begin + n > from.size()) return fail(error, std::string("policy/") + what + ": too short");
    out->clear();
    for (size_t k = 0; k < n; ++k) {
        const int64_t i = from[begin + k];
        if (i < 0 || i >= limit) return fail(error, std::string("policy/") + what + ": index out of range");
        out->push_back(int(i));
    }
    return true;
}

bool load_policy(const TensorFile& f, HidiPolicy* p, std::string* error) {
    int64_t format = 0;
    if (!f.read_i64("policy/format", &format, {1}, error)) return false;
    if (format != kHidiPolicyFormat)
        return fail(error, "policy format " + std::to_string(format) + " is not supported (this build reads " +
                               std::to_string(kHidiPolicyFormat) + ")");
    int64_t dims[6];
    if (!f.read_i64("policy/dims", dims, {6}, error)) return false;
    for (int k = 0; k < 5; ++k)
        if (dims[k] < 1 || dims[k] > (1 << 20)) return fail(error, "policy/dims: bad size");
    p->S = int(dims[0]), p->goal_dim = int(dims[1]), p->G = int(dims[2]), p->A = int(dims[3]), p->c = int(dims[4]);
    p->relative = dims[5] != 0;
    const int S = p->S, G = p->G, A = p->A, in_high = S + p->goal_dim;
    // indices and bounds
    std::vector<int64_t> list;
    if (!read_i64_vector(f, "policy/goal_index", &list, error)) return false;
    const size_t k = p->relative ? size_t(G) : 0;
    if (list.size() != k + 1 || list[0] != int64_t(k))
        return fail(error, "policy/goal_index: expected " + std::to_string(k) + " indices");
    if (!take_indices(list, 1, k, S, "goal_index", &p->goal_index, error)) return false;
    if (!read_i64_vector(f, "policy/zeroed_index", &list, error)) return false;
    const size_t n = list.empty() ? 0 : size_t(list[0] < 0 ? 0 : list[0]);
    if (!take_indices(list, 1, n, S, "zeroed_index", &p->zeroed_index, error)) return false;
    const size_t m = list.size() > n + 1 ? size_t(list[n + 1] < 0 ? 0 : list[n + 1]) : 0;
    if (list.size() != n + m + 2) return fail(error, "policy/zeroed_index: inconsistent lengths");
    if (!take_indices(list, n + 2, m, S, "zeroed_index", &p->manager_zeroed_index, error)) return false;
    p->action_bound.resize(size_t(A));
    p->subgoal_bound.resize(size_t(G));
    if (!f.read_f32("policy/action_bound", p->action_bound.data(), {uint64_t(A)}, error) ||
        !f.read_f32("policy/subgoal_bound", p->subgoal_bound.data(), {uint64_t(G)}, error))
        return false;
    // controller
    if (!load_mlp(f, "policy/controller", S + G, A, &p->low, error)) return false;
    // high level
    int64_t kind[3];
    if (!f.read_i64("policy/high/kind", kind, {3}, error)) return false;
    p->high_kind = kind[0], p->selection = kind[1], p->gp_fitted = kind[2] != 0;
    double epsilon = 0;
    if (!f.read_f64("policy/high/epsilon", &epsilon, {1}, error)) return false;
    if (!(epsilon >= 0.0 && epsilon <= 1.0)) return fail(error, "policy/high/epsilon: not in [0, 1]");
    p->epsilon = float(epsilon);
    if (p->high_kind == kHighTd3) {
        if (!load_mlp(f, "policy/high/actor", in_high, G, &p->high_mlp, error)) return false;
    } else if (p->high_kind == kHighDiffusion) {
        int64_t cfg[5];
        if (!f.read_i64("policy/high/actor/config", cfg, {5}, error)) return false;
        DenoiserConfig dc;
        dc.x_dim = G, dc.cond_dim = in_high, dc.hidden = int(cfg[2]), dc.t_dim = int(cfg[3]), dc.steps = int(cfg[4]);
        if (cfg[0] != G || cfg[1] != in_high || cfg[2] < 1 || cfg[2] > (1 << 20) || cfg[4] > (1 << 20))
            return fail(error, "policy/high/actor/config: does not match the policy's dimensions");
        if (!denoiser_config_valid(dc, error)) return false;
        ParamStore params;
        const Denoiser denoiser(dc, &params);
        if (!denoiser_import(denoiser, f, "policy/high/actor", params.values(), error)) return false;
        p->sampler = DdpmSampler(denoiser, VpSchedule(dc.steps), 1, SamplerMode::acting_packed);
        p->sampler.prepare(params.values());
    } else {
        return fail(error, "policy/high/kind: unknown actor kind " + std::to_string(p->high_kind));
    }
    if (p->selection < kSelectNone || p->selection > kSelectUniform)
        return fail(error, "policy/high/kind: unknown selection rule " + std::to_string(p->selection));
    if (p->selection == kSelectGpMean && p->gp_fitted) {
        int64_t meta[4];
        if (!f.read_i64("policy/high/gp/meta", meta, {4}, error)) return false;
        if (meta[0] != in_high || meta[1] != G || meta[2] < 1 || meta[2] > (1 << 16))
            return fail(error, "policy/high/gp/meta: does not match the policy's dimensions");
        p->gp.reserve(int(meta[2]), in_high, G, meta[3] != 0);
        if (!p->gp.load(f, "policy/high/gp", error)) return false;
        p->gp_ws.reserve(int(meta[2]), in_high, G);
    }
    // episode buffers
    p->subgoal.assign(size_t(G), 0.0f), p->carried.assign(size_t(G), 0.0f);
    p->ag_prev.assign(size_t(G), 0.0f), p->ag_now.assign(size_t(G), 0.0f);
    p->low_in.assign(size_t(S + G), 0.0f), p->high_in.assign(size_t(in_high), 0.0f);
    p->unit.assign(size_t(G), 0.0f);
    p->gp_x.assign(size_t(in_high), 0.0), p->gp_mean.assign(size_t(G), 0.0);
    return true;
}

void write_error(const std::string& message, char* error, size_t error_size) {
    if (error && error_size > 0) std::snprintf(error, error_size, "%s", message.c_str());
}

float clamp_bound(float v, float b) { return v < -b ? -b : (v > b ? b : v); }

// out (n) = in (n) with the given indices set to 0
void copy_zeroed(const float* in, int n, const std::vector<int>& zeroed, float* out) {
    std::memcpy(out, in, sizeof(float) * size_t(n));
    for (int i : zeroed) out[i] = 0.0f;
}

// p->subgoal (G) for the manager input [obs zeroed | goal]
void propose(HidiPolicy* p, const float* obs, const float* goal) {
    const int S = p->S, G = p->G, in = S + p->goal_dim;
    const float* bound = p->subgoal_bound.data();
    float* x = p->high_in.data();
    copy_zeroed(obs, S, p->manager_zeroed_index, x);
    std::memcpy(x + S, goal, sizeof(float) * size_t(p->goal_dim));
    // the selection rule
    if (p->selection == kSelectGpMean && p->gp_fitted && p->rng.uniform() < p->epsilon) {
        for (int k = 0; k < in; ++k) p->gp_x[size_t(k)] = x[k];
        double var = 0;
        p->gp.predict(p->gp_x.data(), 1, p->gp_mean.data(), &var, /*with_noise=*/true, &p->gp_ws);
        for (int d = 0; d < G; ++d) p->subgoal[size_t(d)] = clamp_bound(float(p->gp_mean[size_t(d)]), bound[d]);
        return;
    }
    if (p->selection == kSelectUniform && p->rng.uniform() < p->epsilon) {
        for (int d = 0; d < G; ++d) p->subgoal[size_t(d)] = p->rng.uniform(-bound[d], bound[d]);
        return;
    }
    // the actor's subgoal
    const float* unit;
    if (p->high_kind == kHighDiffusion) {
        p->sampler.sample_prepared(x, 1, &p->rng, p->unit.data());
        unit = p->unit.data();
    } else {
        unit = p->high_mlp.forward(x, 1);
    }
    for (int d = 0; d < G; ++d) p->subgoal[size_t(d)] = unit[d] * bound[d];
}

}  // namespace

extern "C" {

size_t hidi_policy_memory_size(const void* file_bytes, size_t size) { return sizeof(HidiPolicy); }

HidiPolicy* hidi_policy_load(const void* file_bytes, size_t size, void* memory, size_t memory_size,
                             char* error, size_t error_size) {
    if (!memory || memory_size < sizeof(HidiPolicy) || uintptr_t(memory) % alignof(HidiPolicy) != 0) {
        write_error("hidi_policy_load: memory must hold " + std::to_string(sizeof(HidiPolicy)) +
                        " bytes aligned to " + std::to_string(alignof(HidiPolicy)),
                    error, error_size);
        return nullptr;
    }
    TensorFile file;
    std::string message;
    if (!file_bytes || !file.parse(static_cast<const uint8_t*>(file_bytes), size, &message)) {
        write_error("hidi_policy_load: " + (file_bytes ? message : std::string("no file bytes")), error, error_size);
        return nullptr;
    }
    HidiPolicy* p = new (memory) HidiPolicy();
    if (!load_policy(file, p, &message)) {
        p->~HidiPolicy();
        write_error("hidi_policy_load: " + message, error, error_size);
        return nullptr;
    }
    hidi_policy_reset(p, 0);
    return p;
}

void hidi_policy_release(HidiPolicy* policy) {
    if (policy) policy->~HidiPolicy();
}

void hidi_policy_reset(HidiPolicy* p, uint64_t seed) {
    p->rng = Rng(seed, 1);
    p->t = 0;
}

void hidi_policy_act(HidiPolicy* p, const float* obs, const float* goal, float* action) {
    const int G = p->G;
    if (p->relative)
        for (int g = 0; g < G; ++g) p->ag_now[size_t(g)] = obs[p->goal_index[size_t(g)]];
    // the subgoal: carried from the last step, or a new proposal every c steps
    if (p->t > 0) {
        for (int g = 0; g < G; ++g) {
            const size_t k = size_t(g);
            p->carried[k] = p->relative ? p->ag_prev[k] + p->subgoal[k] - p->ag_now[k] : p->subgoal[k];
        }
        p->subgoal.swap(p->carried);
    }
    if (p->t % p->c == 0) propose(p, obs, goal);
    hidi_policy_act_low(p, obs, p->subgoal.data(), action);
    p->ag_prev.swap(p->ag_now);
    ++p->t;
}

void hidi_policy_act_low(HidiPolicy* p, const float* obs, const float* subgoal, float* action) {
    copy_zeroed(obs, p->S, p->zeroed_index, p->low_in.data());
    std::memcpy(p->low_in.data() + p->S, subgoal, sizeof(float) * size_t(p->G));
    const float* t = p->low.forward(p->low_in.data(), 1);
    for (int a = 0; a < p->A; ++a) action[a] = t[a] * p->action_bound[size_t(a)];
}

const float* hidi_policy_subgoal(const HidiPolicy* p) { return p->subgoal.data(); }
int hidi_policy_obs_dim(const HidiPolicy* p) { return p->S; }
int hidi_policy_goal_dim(const HidiPolicy* p) { return p->goal_dim; }
int hidi_policy_subgoal_dim(const HidiPolicy* p) { return p->G; }
int hidi_policy_action_dim(const HidiPolicy* p) { return p->A; }

}  // extern "C"
