// Export and import of an Mlp's weights through core/tensor_file.h. Under a prefix, the entries
//   <prefix>/sizes               i64 (layers + 1)   the layer sizes {in, hidden..., out}
//   <prefix>/hidden_activation   bytes              activation name, e.g. "relu"
//   <prefix>/output_activation   bytes              e.g. "tanh"
//   <prefix>/layer<l>/W          f32 (out x in)
//   <prefix>/layer<l>/b          f32 (out)
// Import checks that the sizes and activations match the network, with a clear message if not,
// and writes the parameters only when every entry is present and well formed.
//
//   TensorFileWriter w;
//   mlp_export(actor, params.values(), "actor", &w);
//   w.write("weights.bin", &err);
//   TensorFile f;
//   if (!f.load("weights.bin", &err) || !mlp_import(actor, f, "actor", params.values(), &err)) ...
#pragma once
#include <string>

#include "core/tensor_file.h"
#include "nn/mlp.h"

// adds net's entries, read from params (the store's values), to writer
void mlp_export(const Mlp& net, const float* params, const std::string& prefix,
                TensorFileWriter* writer);

// reads net's entries from file into params (the store's values); false with *error set when
// an entry is missing or does not match the network (params then unchanged)
bool mlp_import(const Mlp& net, const TensorFile& file, const std::string& prefix, float* params,
                std::string* error);
