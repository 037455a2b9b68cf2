// The embeddable two-level policy: runs a trained agent (controller, high level, GP selection,
// bounds, zeroed indices) from one versioned weight file, with a C-compatible API. Part of the
// constrained build (core nn gp diffusion: no MuJoCo, no OpenMP, no exceptions or RTTI). The
// file is written by rl/policy_export.h (bin/train --export-policy FILE, and DIR/policy.bin at
// the end of every run).
//
//   size_t need = hidi_policy_memory_size(bytes, size);
//   void* block = malloc(need);                                 // caller-owned, max-aligned
//   char err[256];
//   HidiPolicy* p = hidi_policy_load(bytes, size, block, need, err, sizeof err);
//   if (!p) { puts(err); ... }
//   hidi_policy_reset(p, seed);                                 // at every episode start
//   for (...) hidi_policy_act(p, obs, goal, action);            // obs (S), goal (goal_dim) -> (A)
//   hidi_policy_release(p);                                     // before freeing block
//
// Acting is the trainer's evaluation mode (no exploration noise): at steps 0, c, 2c, ... the
// high level proposes a subgoal from [obs with the manager's zeroed indices set to 0 | goal]:
// with probability epsilon the GP's predictive mean clamped to the bounds (or a uniform subgoal
// in the bounds), else the actor's subgoal (a DDPM sample, or the TD3 actor, times the bound);
// in between, relative subgoals carry as ag + g - ag' with ag = obs[goal_index] (absolute ones
// stay). The controller
// acts on [obs with its zeroed indices set to 0 | subgoal]. Every draw comes from
// Rng(seed, 1) of hidi_policy_reset, the construction of Trainer::evaluate's per-episode
// policy stream, so the same seed and inputs give the same actions as the full build.
//
// Memory: the policy object is placed in the caller's block (hidi_policy_memory_size bytes).
// Loading allocates on the heap, and only loading: the file parser (core/tensor_file.h) copies
// every entry, and the networks' packed weights (diffusion/packed_mlp.h, acting_denoiser.h),
// the GP posterior and the episode buffers are std::vector-backed objects that the policy owns
// until hidi_policy_release frees them. (Loading into the caller's block alone would need a
// non-owning view of the file in core/ and caller-memory forms of the nn/ and gp/ objects.)
// After load, hidi_policy_reset and hidi_policy_act allocate nothing, from their first call on
// any thread: they use only what load sized, and the networks run on weights transposed at
// load, so no call reaches the per-thread pack buffer of gemm_nt (core/gemm.h).
//
// File entries (core/tensor_file.h), all under "policy/":
//   format                 i64 (1)   kHidiPolicyFormat
//   dims                   i64 (6)   S, goal_dim, G, A, c, relative (0/1)
//   goal_index             i64 (1 + k)  k, then the observation indices of the achieved goal
//                                    (k = G for relative subgoals, 0 for absolute ones)
//   zeroed_index           i64 (1 + n + 1 + m)  n, the controller's n zeroed indices, m, the
//                                    manager's m zeroed indices
//   action_bound           f32 (A)
//   subgoal_bound          f32 (G)
//   controller/...         the controller's actor (nn/mlp_file.h; tanh output times action_bound)
//   high/kind              i64 (3)   actor (kHighTd3, kHighDiffusion), selection
//                                    (kSelectNone, kSelectGpMean, kSelectUniform), GP fitted (0/1)
//   high/epsilon           f64 (1)
//   high/actor/...         the TD3 actor (nn/mlp_file.h) or the denoiser (diffusion/denoiser_file.h)
//   high/gp/...            the GP posterior (gp/sgpr_posterior.h), when fitted and selected
#pragma once
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
constexpr int64_t kHidiPolicyFormat = 1;
enum HidiPolicyHigh : int64_t { kHighTd3 = 0, kHighDiffusion = 1 };
enum HidiPolicySelection : int64_t { kSelectNone = 0, kSelectGpMean = 1, kSelectUniform = 2 };

extern "C" {
#endif

typedef struct HidiPolicy HidiPolicy;

// bytes of caller memory hidi_policy_load needs (the block must be aligned for any type)
size_t hidi_policy_memory_size(const void* file_bytes, size_t size);
// the policy in file_bytes (size bytes), placed in memory; null with a message in error
// (error_size bytes, may be 0) when the file is truncated, corrupt, of another format version
// or inconsistent, or memory is too small or misaligned
HidiPolicy* hidi_policy_load(const void* file_bytes, size_t size, void* memory,
                             size_t memory_size, char* error, size_t error_size);
// destroys the policy (frees what loading allocated); the block is the caller's again
void hidi_policy_release(HidiPolicy* policy);
// the start of an episode: the next act proposes, draws come from Rng(seed, 1)
void hidi_policy_reset(HidiPolicy* policy, uint64_t seed);
// action (A) for obs (S) and the final goal (goal_dim)
void hidi_policy_act(HidiPolicy* policy, const float* obs, const float* goal, float* action);
// the current subgoal (G), after an act
const float* hidi_policy_subgoal(const HidiPolicy* policy);
// the controller alone: action (A) for obs (S) and a subgoal (G) the caller chose (an external
// planner, a diagnosis); no high level, no carry, no draws, and the episode state is untouched
void hidi_policy_act_low(HidiPolicy* policy, const float* obs, const float* subgoal, float* action);

int hidi_policy_obs_dim(const HidiPolicy* policy);
int hidi_policy_goal_dim(const HidiPolicy* policy);
int hidi_policy_subgoal_dim(const HidiPolicy* policy);
int hidi_policy_action_dim(const HidiPolicy* policy);

#ifdef __cplusplus
}
#endif
