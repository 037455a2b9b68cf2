#include "env/task.h"

#include "env/arm_task.h"
#include "env/maze_task.h"

#include <algorithm>
#include <stdexcept>

Task::Task(Physics physics, TaskInfo info)
    : physics_(std::move(physics)),
      info_(std::move(info)),
      obs_(size_t(info_.obs_dim), 0.0f),
      achieved_(size_t(info_.goal_dim), 0.0f),
      desired_(size_t(info_.goal_dim), 0.0f),
      action_(size_t(info_.action_dim), 0.0) {}

void Task::reset(uint64_t seed, bool eval) {
    rng_ = Rng(seed);
    steps_ = 0;
    reached_ = false;
    mj_resetData(model(), data());
    begin_episode(eval);
    mj_forward(model(), data());
    observe();
}

StepResult Task::step(const float* action) {
    // clip, simulate, observe
    double action_norm2 = 0;
    for (int k = 0; k < info_.action_dim; ++k) {
        action_[k] = std::clamp(double(action[k]), double(info_.action_low[k]), double(info_.action_high[k]));
        action_norm2 += action_[k] * action_[k];
    }
    simulate(action_.data());
    ++steps_;
    observe();

    // reward, success, done
    const double dist = goal_distance();
    StepResult r;
    r.success = dist <= info_.success_threshold;
    const double goal_term = info_.reward == RewardMode::dense ? -dist : (r.success ? 0.0 : -1.0);
    r.reward = float(goal_term - info_.control_cost * action_norm2);
    reached_ |= r.success;
    r.done = steps_ >= info_.episode_length || (info_.early_stop && reached_ && steps_ % 10 == 0);
    return r;
}

void Task::save_state(TaskState* s) const {
    const mjModel* m = model();
    const mjData* d = data();
    s->qpos.assign(d->qpos, d->qpos + m->nq);
    s->qvel.assign(d->qvel, d->qvel + m->nv);
    s->act.assign(d->act, d->act + m->na);
    s->qacc_warmstart.assign(d->qacc_warmstart, d->qacc_warmstart + m->nv);
    s->time = d->time;
    s->step = steps_;
    s->reached = reached_;
    s->desired_goal.assign(desired_.begin(), desired_.end());
    s->rng = rng_.state();
}

void Task::restore_state(const TaskState& s) {
    const mjModel* m = model();
    mjData* d = data();
    if (s.qpos.size() != size_t(m->nq) || s.qvel.size() != size_t(m->nv) || s.act.size() != size_t(m->na) ||
        s.qacc_warmstart.size() != size_t(m->nv) || s.desired_goal.size() != desired_.size())
        throw std::runtime_error(info_.name + ": the saved state does not fit this task's model");
    std::copy(s.qpos.begin(), s.qpos.end(), d->qpos);
    std::copy(s.qvel.begin(), s.qvel.end(), d->qvel);
    std::copy(s.act.begin(), s.act.end(), d->act);
    d->time = s.time;
    steps_ = s.step;
    reached_ = s.reached;
    std::copy(s.desired_goal.begin(), s.desired_goal.end(), desired_.begin());
    rng_.set_state(s.rng);
    // derived quantities (positions the observation reads); mj_forward overwrites the solver's
    // warm start, so that goes back afterwards
    mj_forward(m, d);
    std::copy(s.qacc_warmstart.begin(), s.qacc_warmstart.end(), d->qacc_warmstart);
    observe();
}

void Task::export_xml(const std::string& path) const { write_text_file(path, mjcf()); }

std::unique_ptr<Task> make_task(const TaskConfig& config) {
    std::unique_ptr<Task> task = make_maze_task(config);
    if (!task) task = make_arm_task(config);
    if (!task) {
        std::string known;
        for (const std::string& n : task_names()) known += (known.empty() ? "" : ", ") + n;
        throw std::runtime_error("unknown task '" + config.name + "' (known: " + known + ")");
    }
    task->reset(0, false);
    return task;
}
