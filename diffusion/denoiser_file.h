// Export and import of a Denoiser's weights through core/tensor_file.h. Under a prefix P:
//   P/config   i64 (5)   x_dim, cond_dim, hidden, t_dim, steps
//   P/time     the time MLP's entries (nn/mlp_file.h)
//   P/trunk    the trunk's entries
// Import checks the configuration first (a mismatch names the fields that differ), then the
// MLPs, and writes the parameters only when everything is present and matches.
//
//   TensorFileWriter w;
//   denoiser_export(net, params.values(), "actor", &w);
//   TensorFile f;
//   if (!f.load(path, &err) || !denoiser_import(net, f, "actor", params.values(), &err)) ...
#pragma once
#include <string>

#include "core/tensor_file.h"
#include "diffusion/denoiser.h"

// adds net's entries, read from params (the store's values), to writer
void denoiser_export(const Denoiser& net, const float* params, const std::string& prefix,
                     TensorFileWriter* writer);

// reads net's entries from file into params (the store's values); false with *error set when
// an entry is missing or does not match the network (params then unchanged)
bool denoiser_import(const Denoiser& net, const TensorFile& file, const std::string& prefix,
                     float* params, std::string* error);
