// An owning C++ handle on the embeddable policy of diffusion/policy.h, for programs that are
// free to allocate: it sizes a max-aligned block, loads the policy into it and releases the
// policy when destroyed. The C API stays caller-memory; this only wraps it.
//
//   LoadedPolicy loaded;
//   std::string error;
//   if (!loaded.load(bytes.data(), bytes.size(), &error)) { ... error ... }
//   hidi_policy_act(loaded.get(), obs, goal, action);
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include "diffusion/policy.h"

class LoadedPolicy {
public:
    LoadedPolicy() = default;
    LoadedPolicy(const LoadedPolicy&) = delete;
    LoadedPolicy& operator=(const LoadedPolicy&) = delete;
    ~LoadedPolicy() { hidi_policy_release(policy_); }

    // the policy in file_bytes (size bytes; they need not outlive the call, loading copies what
    // it keeps), replacing any earlier one; false with hidi_policy_load's message in *error
    bool load(const void* file_bytes, size_t size, std::string* error);
    // null until a load succeeds
    HidiPolicy* get() const { return policy_; }

private:
    std::vector<std::max_align_t> block_;
    HidiPolicy* policy_ = nullptr;
};
