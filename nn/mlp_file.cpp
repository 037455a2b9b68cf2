#include "nn/mlp_file.h"

#include <cstdint>
#include <cstring>
#include <vector>

namespace {

std::string layer_name(const std::string& prefix, int l, const char* what) {
    return prefix + "/layer" + std::to_string(l) + "/" + what;
}

std::string sizes_text(const std::vector<int64_t>& sizes) {
    std::string s = "[";
    for (size_t i = 0; i < sizes.size(); ++i) s += (i ? ", " : "") + std::to_string(sizes[i]);
    return s + "]";
}

// the activation name stored under name must be expected
bool check_activation(const TensorFile& file, const std::string& name, Activation expected,
                      std::string* error) {
    const TensorEntry* e = file.find(name);
    if (!e || e->dtype != DType::u8 || e->shape.size() != 1) {
        *error = "missing or malformed entry '" + name + "'";
        return false;
    }
    const std::string stored(e->bytes.begin(), e->bytes.end());
    if (stored != activation_name(expected)) {
        *error = "'" + name + "' is " + stored + " in the file but " +
                 activation_name(expected) + " in the network";
        return false;
    }
    return true;
}

}  // namespace

void mlp_export(const Mlp& net, const float* params, const std::string& prefix,
                TensorFileWriter* writer) {
    std::vector<int64_t> sizes(net.sizes().begin(), net.sizes().end());
    writer->add_i64(prefix + "/sizes", sizes.data(), {uint64_t(sizes.size())});
    const char* hidden = activation_name(net.hidden_activation());
    const char* output = activation_name(net.output_activation());
    writer->add_bytes(prefix + "/hidden_activation", hidden, std::strlen(hidden));
    writer->add_bytes(prefix + "/output_activation", output, std::strlen(output));
    for (int l = 0; l < net.layer_count(); ++l) {
        const MlpLayer& layer = net.layer(l);
        writer->add_f32(layer_name(prefix, l, "W"), params + layer.weight,
                        {uint64_t(layer.out), uint64_t(layer.in)});
        writer->add_f32(layer_name(prefix, l, "b"), params + layer.bias, {uint64_t(layer.out)});
    }
}

bool mlp_import(const Mlp& net, const TensorFile& file, const std::string& prefix, float* params,
                std::string* error) {
    // the layer sizes first, so a mismatch names both shapes
    const std::vector<int64_t> expected(net.sizes().begin(), net.sizes().end());
    const std::string sizes_name = prefix + "/sizes";
    const TensorEntry* sizes_entry = file.find(sizes_name);
    if (!sizes_entry || sizes_entry->dtype != DType::i64 || sizes_entry->shape.size() != 1) {
        *error = "missing or malformed entry '" + sizes_name + "'";
        return false;
    }
    std::vector<int64_t> stored(size_t(sizes_entry->shape[0]));
    if (!file.read_i64(sizes_name, stored.data(), sizes_entry->shape, error)) return false;
    if (stored != expected) {
        *error = "'" + prefix + "' has layer sizes " + sizes_text(stored) + " in the file but " +
                 sizes_text(expected) + " in the network";
        return false;
    }
    if (!check_activation(file, prefix + "/hidden_activation", net.hidden_activation(), error) ||
        !check_activation(file, prefix + "/output_activation", net.output_activation(), error))
        return false;
    // every layer into a staging copy, then into params once all have been read
    std::vector<float> staged(size_t(net.param_count()));   // the network's range of params
    for (int l = 0; l < net.layer_count(); ++l) {
        const MlpLayer& layer = net.layer(l);
        float* W = staged.data() + (layer.weight - net.param_offset());
        float* b = staged.data() + (layer.bias - net.param_offset());
        if (!file.read_f32(layer_name(prefix, l, "W"), W, {uint64_t(layer.out), uint64_t(layer.in)},
                           error) ||
            !file.read_f32(layer_name(prefix, l, "b"), b, {uint64_t(layer.out)}, error))
            return false;
    }
    std::memcpy(params + net.param_offset(), staged.data(), staged.size() * sizeof(float));
    return true;
}
