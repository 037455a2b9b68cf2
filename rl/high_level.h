// The high level (manager) the trainer drives: it proposes a subgoal every c steps and trains
// on the manager replay, relabeling stored subgoals with the controller when it corrects them.
// HIRO's TD3 manager (rl/hiro_manager.h) and the diffusion actor with a GP prior
// (rl/hidi_manager.h) implement the same calls, so the controller and the loop never change.
#pragma once
#include <cstdint>
#include <string>

#include "core/rng.h"
#include "core/tensor_file.h"
#include "rl/replay_buffer.h"
#include "rl/td3.h"

// what one training call did, summed over its iterations (the trainer averages for train.csv)
struct HighStats {
    double critic_loss = 0;
    double actor_loss = 0;
    double mean_q = 0;
    // the actor loss's terms and its gradient's parts (rl/hidi_manager.h HidiActorLoss); hiro:
    // actor_dpg = actor_loss = -mean Q1, the rest 0
    double actor_dm = 0, actor_gp = 0, actor_dpg = 0;
    double dm_grad_norm = 0, policy_grad_norm = 0;
    int iterations = 0;
    int relabeled_changed = 0;   // relabeled subgoals that differ from the stored one
    int gp_fits = 0;             // GP prior fits that succeeded (after_env_step)
    int gp_fit_failures = 0;     // and those that failed (the previous posterior stays)

    HighStats& operator+=(const HighStats& o) {
        critic_loss += o.critic_loss, actor_loss += o.actor_loss, mean_q += o.mean_q;
        actor_dm += o.actor_dm, actor_gp += o.actor_gp, actor_dpg += o.actor_dpg;
        dm_grad_norm += o.dm_grad_norm, policy_grad_norm += o.policy_grad_norm;
        iterations += o.iterations, relabeled_changed += o.relabeled_changed;
        gp_fits += o.gp_fits, gp_fit_failures += o.gp_fit_failures;
        return *this;
    }
};

class HighLevel {
public:
    virtual ~HighLevel() = default;

    // subgoal (G) for a decision at input (S + goal_dim) = [state, final goal] as the manager
    // sees them; explore adds the exploration noise (clipped to the subgoal bounds). Every draw
    // of the decision (noise, a sampled subgoal, a selection rule) comes from rng; evaluation
    // (explore false) passes a stream of its own, so it never moves the training stream.
    virtual void propose(const float* input, bool explore, Rng* rng, float* subgoal) = 0;

    // iterations manager updates from buffer; controller relabels the stored subgoals
    virtual HighStats train(const HighReplayBuffer& buffer, const Td3& controller, int iterations,
                            Rng* rng) = 0;

    // called after every training env step (steps: the run's env steps so far), for work on
    // an env-step schedule (the GP refits); counts what it did into *stats. Nothing by default.
    virtual void after_env_step(int64_t steps, Rng* rng, HighStats* stats) {}

    // everything needed to continue bit for bit, under prefix
    virtual void save(TensorFileWriter* writer, const std::string& prefix) const = 0;
    virtual bool load(const TensorFile& file, const std::string& prefix, std::string* error) = 0;

    // the evaluation-mode acting of this high level under prefix, in the entries of the
    // embeddable policy file (diffusion/policy.h: P/kind, P/epsilon, P/actor, P/gp)
    virtual void export_policy(TensorFileWriter* writer, const std::string& prefix) const = 0;
};
