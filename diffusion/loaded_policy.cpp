#include "diffusion/loaded_policy.h"

bool LoadedPolicy::load(const void* file_bytes, size_t size, std::string* error) {
    hidi_policy_release(policy_);
    policy_ = nullptr;
    const size_t need = hidi_policy_memory_size(file_bytes, size);
    block_.assign(need / sizeof(std::max_align_t) + 1, std::max_align_t{});
    char message[256] = "";
    policy_ = hidi_policy_load(file_bytes, size, block_.data(), block_.size() * sizeof(std::max_align_t), message,
                               sizeof message);
    if (!policy_) *error = message;
    return policy_ != nullptr;
}
