#include "rl/policy_export.h"

#include <vector>

#include "diffusion/policy.h"
#include "nn/mlp_file.h"

void write_policy(const Trainer& trainer, TensorFileWriter* writer) {
    const HrlShape& shape = trainer.shape();
    const int64_t format = kHidiPolicyFormat;
    writer->add_i64("policy/format", &format, {1});
    const int64_t dims[6] = {shape.state_dim, shape.goal_dim, shape.subgoal_dim, shape.action_dim, shape.c,
                             shape.relative ? 1 : 0};
    writer->add_i64("policy/dims", dims, {6});
    // the achieved goal's observation indices after their count (none for absolute subgoals)
    std::vector<int64_t> goal_index{int64_t(shape.goal_index.size())};
    goal_index.insert(goal_index.end(), shape.goal_index.begin(), shape.goal_index.end());
    writer->add_i64("policy/goal_index", goal_index.data(), {uint64_t(goal_index.size())});
    // the controller's zeroed indices, then the manager's, each after its count
    std::vector<int64_t> zeroed{int64_t(shape.zeroed_index.size())};
    zeroed.insert(zeroed.end(), shape.zeroed_index.begin(), shape.zeroed_index.end());
    zeroed.push_back(int64_t(shape.manager_zeroed_index.size()));
    zeroed.insert(zeroed.end(), shape.manager_zeroed_index.begin(), shape.manager_zeroed_index.end());
    writer->add_i64("policy/zeroed_index", zeroed.data(), {uint64_t(zeroed.size())});
    writer->add_f32("policy/action_bound", shape.action_bound.data(), {uint64_t(shape.action_dim)});
    writer->add_f32("policy/subgoal_bound", shape.subgoal_bound.data(), {uint64_t(shape.subgoal_dim)});
    const Td3& low = trainer.controller().td3();
    mlp_export(low.actor(), low.actor_params().values(), "policy/controller", writer);
    trainer.high_level().export_policy(writer, "policy/high");
}

bool export_policy(const Trainer& trainer, const std::string& path, std::string* error) {
    TensorFileWriter writer;
    write_policy(trainer, &writer);
    return writer.write(path, error);
}
