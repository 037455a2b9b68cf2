#include "rl/hiro_manager.h"

#include <algorithm>

#include "diffusion/policy.h"
#include "nn/mlp_file.h"
#include "rl/controller.h"

HiroManager::HiroManager(const HrlShape& shape, const TrainConfig& config, const Td3& controller, Rng* rng)
    : shape_(shape),
      td3_(level_td3_config(config.high, shape.high_input_dim(), shape.subgoal_dim, shape.subgoal_bound), rng),
      batch_(shape, config, controller) {}

void HiroManager::propose(const float* input, bool explore, Rng* rng, float* subgoal) {
    td3_.act(input, 1, subgoal);
    if (!explore) return;
    for (int g = 0; g < shape_.subgoal_dim; ++g) {
        const float b = shape_.subgoal_bound[size_t(g)];
        subgoal[g] = std::clamp(subgoal[g] + shape_.high_noise * rng->normal(), -b, b);
    }
}

HighStats HiroManager::train(const HighReplayBuffer& buffer, const Td3& controller, int iterations, Rng* rng) {
    HighStats stats;
    if (buffer.size() == 0) return stats;
    for (int it = 0; it < iterations; ++it) {
        batch_.sample(buffer, controller, rng, &stats);
        const HighBatch& t = batch_.transitions();
        const Td3Stats s = td3_.update(
            {batch_.x(), batch_.subgoals(), t.reward.data(), batch_.x2(), t.done.data(), batch_.size()}, rng);
        stats.critic_loss += s.critic_loss;
        stats.actor_loss += s.actor_loss;
        stats.actor_dpg += s.actor_loss;
        stats.mean_q += s.mean_q1;
        ++stats.iterations;
    }
    return stats;
}

void HiroManager::save(TensorFileWriter* writer, const std::string& prefix) const { td3_.save(writer, prefix); }

void HiroManager::export_policy(TensorFileWriter* writer, const std::string& prefix) const {
    const int64_t kind[3] = {kHighTd3, kSelectNone, 0};
    writer->add_i64(prefix + "/kind", kind, {3});
    const double epsilon = 0.0;
    writer->add_f64(prefix + "/epsilon", &epsilon, {1});
    mlp_export(td3_.actor(), td3_.actor_params().values(), prefix + "/actor", writer);
}

bool HiroManager::load(const TensorFile& file, const std::string& prefix, std::string* error) {
    return td3_.load(file, prefix, error);
}
