#include "diffusion/denoiser_file.h"

#include <cstdint>
#include <cstring>
#include <vector>

#include "nn/mlp_file.h"

namespace {

constexpr int kConfigFields = 5;
const char* const kConfigNames[kConfigFields] = {"x_dim", "cond_dim", "hidden", "t_dim", "steps"};

void config_values(const DenoiserConfig& c, int64_t* out) {
    out[0] = c.x_dim;
    out[1] = c.cond_dim;
    out[2] = c.hidden;
    out[3] = c.t_dim;
    out[4] = c.steps;
}

}  // namespace

void denoiser_export(const Denoiser& net, const float* params, const std::string& prefix,
                     TensorFileWriter* writer) {
    int64_t config[kConfigFields];
    config_values(net.config(), config);
    writer->add_i64(prefix + "/config", config, {uint64_t(kConfigFields)});
    mlp_export(net.time_mlp(), params, prefix + "/time", writer);
    mlp_export(net.trunk(), params, prefix + "/trunk", writer);
}

bool denoiser_import(const Denoiser& net, const TensorFile& file, const std::string& prefix,
                     float* params, std::string* error) {
    // the configuration first, so a mismatch says which sizes differ
    int64_t stored[kConfigFields], expected[kConfigFields];
    config_values(net.config(), expected);
    if (!file.read_i64(prefix + "/config", stored, {uint64_t(kConfigFields)}, error)) return false;
    std::string diff;
    for (int f = 0; f < kConfigFields; ++f)
        if (stored[f] != expected[f])
            diff += std::string(diff.empty() ? "" : ", ") + kConfigNames[f] + " " +
                    std::to_string(stored[f]) + " in the file but " + std::to_string(expected[f]) +
                    " in the network";
    if (!diff.empty()) {
        *error = "denoiser '" + prefix + "': " + diff;
        return false;
    }
    // both MLPs into a staging copy of the network's range, then into params
    const size_t end = size_t(net.param_offset()) + size_t(net.param_count());
    std::vector<float> staged(params, params + end);
    if (!mlp_import(net.time_mlp(), file, prefix + "/time", staged.data(), error) ||
        !mlp_import(net.trunk(), file, prefix + "/trunk", staged.data(), error))
        return false;
    std::memcpy(params + net.param_offset(), staged.data() + net.param_offset(),
                size_t(net.param_count()) * sizeof(float));
    return true;
}
