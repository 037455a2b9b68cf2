// Export of a trained agent's evaluation-mode policy to the embeddable weight file that
// diffusion/policy.h loads (its entry list is documented there): the controller's actor, the
// high level's actor (TD3 actor or denoiser), its GP posterior and epsilon for selection, the
// bounds, the zeroed and goal indices, c and the relative flag, with a format version.
//
//   Trainer trainer(config);
//   trainer.resume(folder);
//   std::string err;
//   if (!export_policy(trainer, folder + "/policy.bin", &err)) ...
#pragma once
#include <string>

#include "core/tensor_file.h"
#include "rl/trainer.h"

// adds the policy's entries (under "policy/") to writer
void write_policy(const Trainer& trainer, TensorFileWriter* writer);
// writes the policy file to path (via PATH.tmp and a rename); false with *error on failure
bool export_policy(const Trainer& trainer, const std::string& path, std::string* error);
