// A goal-conditioned MuJoCo task of the suite (spec envs.md) and the factory that builds one.
//
// reset(seed, eval) draws the start and the goal (the training goal distribution, or the fixed
// evaluation goal when eval); step(action) clips the action to its bounds, runs the physics
// substeps and returns reward, done and success, leaving the observation and the goals in the
// task's own buffers. Nothing is allocated per step. Example:
//
//   std::unique_ptr<Task> task = make_task(config);   // throws std::runtime_error on bad config
//   const TaskInfo& info = task->info();
//   task->reset(seed, /*eval=*/false);
//   StepResult r = task->step(action);                // action (info.action_dim)
//   const float* obs = task->observation();           // (info.obs_dim)
//   const float* ag = task->achieved_goal();          // (info.goal_dim)
//
// Explicit state: save_state / restore_state cover qpos, qvel, act, the solver warm start, time,
// the step counter, the goal and the random stream, so the rest of an episode replays bit for bit.
#pragma once
#include "env/physics.h"
#include "env/task_config.h"
#include "env/task_map.h"
#include "env/task_state.h"
#include "core/rng.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

struct TaskInfo {
    std::string name;
    std::string description;            // agent, maze and cell size, in words
    int obs_dim = 0;
    int action_dim = 0;
    int goal_dim = 0;
    std::vector<float> action_low;      // (action_dim)
    std::vector<float> action_high;     // (action_dim)
    std::vector<float> goal_low;        // (goal_dim) a box holding every achievable goal
    std::vector<float> goal_high;       // (goal_dim)
    std::vector<float> subgoal_bound;   // (goal_dim) default high-level subgoals lie in [-b, b]
    int manager_period = 10;            // c: high-level decision every c steps
    bool relative_subgoals = true;      // subgoals are offsets of x,y (mazes), else absolute
    int xy_index[2] = {-1, -1};         // x, y in the observation (-1: none), zeroed for the low level
    bool zero_xy_everywhere = false;    // --image: zero x,y in every network input of both levels
    int image_offset = -1;              // first of the 75 top-down view values, -1 without --image
    int episode_length = 0;
    float success_threshold = 0;        // success when the goal distance is at most this
    RewardMode reward = RewardMode::dense;   // resolved: dense or sparse
    float control_cost = 0;             // reward also subtracts control_cost * ||action||^2
    bool early_stop = false;            // done at the next multiple of 10 steps after success
    float stochastic_sigma = 0;         // x,y noise per step (0: off)
    int physics_steps = 1;              // mj_step calls per env step
};

struct StepResult {
    float reward = 0;
    bool done = false;      // episode length reached, or the early stop
    bool success = false;   // the goal distance is within the threshold after this step
};

class Task {
public:
    virtual ~Task() = default;

    const TaskInfo& info() const { return info_; }

    // a new episode from seed: start state, goal, and the random stream for the episode's noise
    void reset(uint64_t seed, bool eval);
    StepResult step(const float* action);   // action (action_dim), clipped to the bounds

    const float* observation() const { return obs_.data(); }        // (obs_dim)
    const float* achieved_goal() const { return achieved_.data(); } // (goal_dim)
    const float* desired_goal() const { return desired_.data(); }   // (goal_dim)
    int64_t step_index() const { return steps_; }                    // steps taken this episode

    void save_state(TaskState* state) const;   // reuses state's buffers
    // throws std::runtime_error when the state does not fit this task's model
    void restore_state(const TaskState& state);

    // the MJCF the model was compiled from, and a copy written to a file (throws on failure)
    const std::string& mjcf() const { return physics_.mjcf(); }
    void export_xml(const std::string& path) const;

    // what a top-down picture shows (walls, chasms, blocks now, starts, evaluation goal)
    virtual TaskMap map() const = 0;

    // the distance that decides success and reward, in the current state
    virtual double goal_distance() const = 0;

    // the physics, for tools and tests
    const mjModel* model() const { return physics_.model(); }
    mjData* data() const { return physics_.data(); }

protected:
    Task(Physics physics, TaskInfo info);

    // the pieces each task defines; all read and write physics_ and rng_
    virtual void begin_episode(bool eval) = 0;           // start qpos/qvel and desired_, after mj_resetData
    virtual void simulate(const double* action) = 0;     // one env step of physics; action (action_dim), clipped
    virtual void observe() = 0;                          // obs_ and achieved_ from the current state

    Physics physics_;
    TaskInfo info_;
    Rng rng_;
    std::vector<float> obs_;        // (obs_dim)
    std::vector<float> achieved_;   // (goal_dim)
    std::vector<float> desired_;    // (goal_dim)
    int64_t steps_ = 0;

private:
    std::vector<double> action_;    // (action_dim) the clipped action
    bool reached_ = false;
};

// Builds a task and resets it with seed 0; throws std::runtime_error with a clear message on an
// unknown name, an option the task does not support, or a model that fails to load.
std::unique_ptr<Task> make_task(const TaskConfig& config);
