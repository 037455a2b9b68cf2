// Everything a training run is configured by, with the defaults of spec algorithm.md §1, and
// the option table that reads it from flags (--key value) or config files (key = value lines)
// and writes it back, so a run folder records the full resolved configuration.
//
//   TrainConfig cfg;                                   // hidi on AntMaze, the spec's defaults
//   if (!set_train_option(cfg, "low-actor-lr", "3e-4", &error)) ...
//   if (!read_train_config_file("my.conf", cfg, &error)) ...
//   std::string text = train_config_text(cfg);         // every key = value, one per line
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "env/task_config.h"

// one TD3 level (controller or manager)
struct LevelConfig {
    double actor_lr = 1e-4;
    double critic_lr = 1e-3;
    double critic_weight_decay = 1e-4;
    double gamma = 0.99;
    double tau = 0.005;
    double policy_noise = 0.2;   // target smoothing, absolute units
    double noise_clip = 0.5;
    double expl_noise = -1;      // Gaussian exploration sigma; < 0: the task's default
    int hidden = 300;
    int batch = 128;
    int64_t buffer = 200000;
};

// the HIDI high level and its variants (spec algorithm.md §2-§4; rl/hidi_manager.h)
struct HidiConfig {
    int diffusion_steps = 5;            // N
    int diffusion_hidden = 256;         // width of the denoiser trunk's three hidden layers
    double diffusion_lr = 3e-4;         // actor Adam learning rate (choice)
    double diffusion_grad_clip = 1.0;   // actor gradient norm clip (choice); 0: none
    double psi = 1e-3;                  // weight of L_gp
    double eta = 5;                     // weight of L_dpg
    double epsilon = 0.1;               // probability of the GP mean (or a uniform subgoal) at a decision
    double ema_decay = 0.995;           // the EMA actor that gives the critic's target subgoals
    int ema_every = 5;                  // an EMA step every this many actor updates
    int64_t ema_start = 1000;           // and none before this update
    int gp_inducing = 64;               // M (choice)
    int gp_data = 2048;                 // the GP fits on this many most recent relabeled pairs
    int64_t gp_refit_every = 1000;      // env steps between GP fits
    bool gp_ard = false;                // one lengthscale per input (false: one shared)
    int gp_adam_steps = 10;             // Adam steps on the bound per fit (choice)
    double gp_lr = 0.01;                // their learning rate
    bool eval_selection = true;         // the selection rule also at evaluation (without noise)
};

struct TrainConfig {
    TaskConfig task;
    std::string method = "hidi";
    uint64_t seed = 0;
    int64_t steps = 1000000;
    int64_t eval_every = 5000;
    int eval_episodes = 5;
    int64_t checkpoint_every = 50000;   // rounded up to the next episode end
    int64_t log_every = 5000;           // a train.csv row every this many steps (at episode ends)
    int threads = 1;
    // "highest": float32 products; "high": bf16x3 products on AMX where the CPU has it (the
    // opt-in kernel family of core/gemm.h; elsewhere float32)
    std::string matmul_precision = "highest";
    std::string out;                    // run folder; empty: runs/<env>-<method>-seed<seed>

    LevelConfig low;    // controller: gamma 0.95 by default
    LevelConfig high;   // manager
    int manager_period = 0;             // c; 0: the task's
    double subgoal_bound_scale = 1.0;   // multiplies the task's subgoal bounds
    double high_reward_scale = 0.1;     // manager reward = this * sum of env rewards over c steps
    double intrinsic_scale = 1.0;       // scale of the controller's -||ag + g - ag'||
    int correction_draws = 10;          // Gaussian candidates of the off-policy correction
    double correction_sigma = 0.5;      // their sigma, as a fraction of the subgoal bound
    bool correction = true;             // HIRO off-policy relabeling (relative subgoals only)
    bool inner_dones = true;            // controller transitions end at every subgoal period
    int64_t low_iterations = 0;         // controller updates per episode end; 0: episode steps
    int64_t high_iterations = 0;        // manager updates; 0: ceil(episode steps / 10)
    int64_t high_warmup_steps = 0;      // before this env step: uniform subgoals, no manager updates
    HidiConfig hidi;                    // the diffusion high level (methods hidi*, hiro-gp)

    TrainConfig() { low.gamma = 0.95; }
};

// the methods --method accepts
const std::vector<std::string>& method_names();

// sets one option by key (leading dashes optional); false with *error set for an unknown key or
// a bad value. Task keys (env, reward, stochastic, image, ...) go to config.task.
bool set_train_option(TrainConfig& config, const std::string& key, const std::string& value,
                      std::string* error);
// whether key (leading dashes optional) is an option; *takes_value is false for switches such
// as "image" that may stand alone on a command line
bool find_train_option(const std::string& key, bool* takes_value);

// reads "key = value" lines ('#' starts a comment, blank lines skipped); errors name the line
bool read_train_config_file(const std::string& path, TrainConfig& config, std::string* error);
bool parse_train_config_text(const std::string& text, const std::string& source,
                             TrainConfig& config, std::string* error);

// every option as "key = value" lines, in table order; parse_train_config_text reads it back
std::string train_config_text(const TrainConfig& config);

// the options with their defaults and help, for --help
std::string train_options_help();

// the run folder the config names (its out, or the default from env, method and seed)
std::string run_folder(const TrainConfig& config);
