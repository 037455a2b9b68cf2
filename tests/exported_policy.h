// A trainer's evaluation-mode policy as an embedder gets it: written to a policy file's bytes
// (rl/policy_export.h) and loaded through the embeddable C API, for the tests that compare the
// two.
//
//   LoadedPolicy loaded;
//   load_exported_policy(trainer, &loaded);
//   hidi_policy_act(loaded.get(), obs, goal, action);
#pragma once
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "core/tensor_file.h"
#include "diffusion/loaded_policy.h"
#include "rl/policy_export.h"
#include "rl/trainer.h"
#include "tests/check.h"

inline void load_exported_policy(const Trainer& trainer, LoadedPolicy* out) {
    TensorFileWriter writer;
    write_policy(trainer, &writer);
    const std::vector<uint8_t> bytes = writer.serialize();
    std::string error;
    if (!out->load(bytes.data(), bytes.size(), &error)) std::fprintf(stderr, "%s\n", error.c_str());
    CHECK(out->get() != nullptr);
}
