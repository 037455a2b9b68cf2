// The training loop of the two-level agent (spec algorithm.md §1) and its run folder.
//
// Episodes run with exploration; at each episode end the controller trains `episode steps`
// iterations and the manager ceil(episode steps / 10); the manager also sees every env step
// (HighLevel::after_env_step: the GP refits). With high_warmup_steps, decisions before that env
// step are uniform subgoals in the bounds (drawn from the training stream) and the manager does
// not train until an episode ends past it. Every eval_every steps (at the next episode end)
// eval_episodes episodes run on the task's evaluation goal without noise, the manager's draws
// (a sampled subgoal, a selection rule) from a stream seeded per evaluation episode, so an
// evaluation changes no training state. The run folder gets
//   config.txt   the resolved configuration (written by the caller, see apps/train.cpp)
//   eval.csv     step, success_rate, mean_return, mean_final_distance, reachability,
//                subgoal_length, subgoal_saturated (of the evaluation's decisions), wall_seconds
//   train.csv    step, episodes, low/high critic loss, actor loss, mean Q, relabeled subgoals
//                changed, GP fits and failed fits, the HIDI actor loss's terms and gradient norms,
//                the saturated share of subgoals and of actions, the distance moved per step,
//                steps_per_s, wall_seconds
//   checkpoint.bin  everything needed to continue bit for bit (networks, optimiser moments,
//                replay buffers, random streams, counters, the CSV lengths)
// Checkpoints are written at episode ends (every checkpoint_every steps, and at the end), to a
// temporary file renamed into place, so a kill leaves the previous one intact. A run resumed
// from a checkpoint writes the same eval.csv rows (wall_seconds aside) as one never stopped.
//
// A NaN or an infinity (an observation, an action, a subgoal, a loss or mean Q of the updates, a
// checkpoint entry) stops the run with a NumericFault (rl/numeric_fault.h) naming it, the step
// and the episode, before a checkpoint of the diverged state is written.
//
// The constructor switches the calling thread to flush-to-zero (core/float_env.h): train on the
// thread that built the trainer.
//
//   Trainer trainer(config);                       // throws std::runtime_error on bad config
//   trainer.start(folder);                         // or trainer.resume(folder)
//   trainer.run([](const TrainProgress& p) { ... });
#pragma once
#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/rng.h"
#include "env/task.h"
#include "rl/controller.h"
#include "rl/high_level.h"
#include "rl/hrl_shape.h"
#include "rl/replay_buffer.h"
#include "rl/train_config.h"

struct EvalResult {
    double success_rate = 0;
    double mean_return = 0;
    double mean_final_distance = 0;
    double reachability = 0;        // mean ||subgoal target - achieved goal c steps later||
    double subgoal_length = 0;      // mean ||g|| of the decisions (relative: the displacement asked for)
    double subgoal_saturated = 0;   // fraction of the decisions' components within 1% of their bound
};

struct TrainProgress {
    int64_t step = 0;
    int64_t total = 0;
    bool has_eval = false;
    EvalResult last_eval;
};

// the seed of episode `episode` of evaluation `index` in a run seeded run_seed: the task resets
// with it, and Rng(seed, 1) is the stream of the manager's draws there (a sampled subgoal, the
// selection rule), the stream hidi_policy_reset(policy, seed) gives the embeddable policy
uint64_t eval_episode_seed(uint64_t run_seed, int64_t index, int episode);

class Trainer {
public:
    // the run folder's CSV files (names and headers in trainer.cpp)
    enum CsvFile { kEvalCsv, kTrainCsv, kTimingCsv, kTraceCsv, kCsvCount };

    explicit Trainer(const TrainConfig& config);
    ~Trainer();

    // a fresh run in folder (which holds config.txt): writes the CSV headers
    void start(const std::string& folder);
    // continues the run in folder from its checkpoint.bin; throws std::runtime_error if the
    // checkpoint is missing, corrupt or from another configuration
    void resume(const std::string& folder);
    // trains until config.steps env steps; progress is called after every episode
    void run(const std::function<void(const TrainProgress&)>& progress);
    // one training episode and what its end schedules: the updates, a train.csv row, an
    // evaluation, a checkpoint (run is these until config.steps, then a last checkpoint)
    void run_episode();

    // eval_episodes episodes on the evaluation goal, seeded by index (no training state changes)
    EvalResult evaluate(int64_t index);

    int64_t steps_done() const { return total_steps_; }
    const HrlShape& shape() const { return shape_; }
    const TrainConfig& config() const { return config_; }
    // the agent's two levels (the embeddable policy export, tests)
    Controller& controller() { return *controller_; }
    const Controller& controller() const { return *controller_; }
    HighLevel& high_level() { return *manager_; }
    const HighLevel& high_level() const { return *manager_; }

private:
    void train_at_episode_end(int episode_steps);
    void write_eval_row(const EvalResult& r);
    void write_train_row();
    void save_checkpoint();
    double wall_seconds() const;
    // throw NumericFault(what + the step and episode)
    [[noreturn]] void numeric_fault(const std::string& what) const;
    // numeric_fault naming the first non-finite of one level's summed update statistics
    void check_finite(const char* level, double critic_loss, double actor_loss, double mean_q) const;

    TrainConfig config_;
    std::string folder_;
    std::unique_ptr<Task> task_, eval_task_;
    HrlShape shape_;
    Rng rng_;
    std::unique_ptr<Controller> controller_;
    std::unique_ptr<HighLevel> manager_;
    std::unique_ptr<LowReplayBuffer> low_buffer_;
    std::unique_ptr<HighReplayBuffer> high_buffer_;

    // counters (checkpointed)
    int64_t total_steps_ = 0, episodes_ = 0, evals_done_ = 0;
    int64_t next_eval_ = 0, next_checkpoint_ = 0, next_log_ = 0;
    double wall_before_ = 0;   // wall seconds of earlier sessions of this run
    // train.csv accumulators since the last row (checkpointed)
    LowStats low_sum_;
    HighStats high_sum_;
    int64_t log_start_step_ = 0;
    double log_start_wall_ = 0;
    // over the training steps since the last row: action components within 1% of their bound,
    // and the sum of ||ag' - ag|| (how far the low level moves the achieved goal per step)
    double saturated_actions_ = 0, step_distance_ = 0;
    // over the decisions since the last row: subgoal components within 1% of their bound (after
    // the exploration noise, as stored), and the decisions
    double saturated_subgoals_ = 0, window_decisions_ = 0;

    TrainProgress progress_;
    double t_start_ = 0;
    FILE* csv_[kCsvCount] = {};
    // per step of the first episode of the last evaluation: achieved goal (G) then the
    // active subgoal's target (G)
    std::vector<float> trace_;
    // high-level decisions during training and their wall time (checkpointed), for timing.csv
    int64_t high_decisions_ = 0;           // the high level's own decisions (not the warm-up's)
    double high_decision_seconds_ = 0;     // and the time they took

    // episode buffers (sized once)
    std::vector<float> obs_, obs2_, ag_, ag2_, subgoal_, next_subgoal_, action_;
    std::vector<float> low_in_, low_in2_, high_in_;
    std::vector<float> seg_states_, seg_actions_, seg_start_, seg_subgoal_;
};

// a new high level for config.method
std::unique_ptr<HighLevel> make_high_level(const HrlShape& shape, const TrainConfig& config,
                                           const Td3& controller, Rng* rng);
