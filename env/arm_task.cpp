#include "env/arm_task.h"

#include "env/arm.h"

#include <cmath>
#include <stdexcept>

namespace {

constexpr int arm_manager_period = 5;
constexpr int arm_episode_length = 100;
constexpr double arm_threshold = 0.25;
constexpr const char* arm_joints[arm_joint_dim] = {"r_shoulder_pan_joint", "r_shoulder_lift_joint",
                                                   "r_upper_arm_roll_joint", "r_elbow_flex_joint",
                                                   "r_forearm_roll_joint", "r_wrist_flex_joint",
                                                   "r_wrist_roll_joint"};

// what the two arm tasks share; goal_dim, obs_dim and the goal box are the caller's
TaskInfo arm_task_info(const TaskConfig& config, const char* name, const char* description, double ctrl_limit,
                       double control_cost, int physics_steps) {
    if (config.stochastic_sigma > 0 || config.image)
        throw std::runtime_error("--stochastic and --image apply to the maze tasks only");
    TaskInfo info;
    info.name = name;
    info.description = description;
    info.action_dim = arm_joint_dim;
    info.action_low.assign(arm_joint_dim, float(-ctrl_limit));
    info.action_high.assign(arm_joint_dim, float(ctrl_limit));
    info.manager_period = arm_manager_period;
    info.relative_subgoals = false;
    info.episode_length = config.episode_length > 0 ? config.episode_length : arm_episode_length;
    info.success_threshold = float(arm_threshold);
    info.reward = config.reward == RewardMode::task_default ? RewardMode::sparse : config.reward;
    info.control_cost = float(control_cost);
    info.early_stop = config.early_stop == Switch::on;
    info.physics_steps = physics_steps;
    return info;
}

// the arm's joints must be the first seven dofs, with one motor each
void check_arm_model(const Physics& p) {
    for (int k = 0; k < arm_joint_dim; ++k) {
        if (p.joint_qpos(arm_joints[k]) != k || p.joint_dof(arm_joints[k]) != k)
            throw std::runtime_error(std::string("the arm joint '") + arm_joints[k] + "' must be dof " +
                                     std::to_string(k));
    }
    if (p.model()->nu != arm_joint_dim) throw std::runtime_error("the arm model needs 7 actuators");
}

double distance3(const double* a, const double* b) {
    const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
    return std::sqrt(dx * dx + dy * dy + dz * dz);
}

void set_ctrl_and_step(const mjModel* m, mjData* d, const double* action, int steps) {
    for (int k = 0; k < arm_joint_dim; ++k) d->ctrl[k] = action[k];
    for (int s = 0; s < steps; ++s) mj_step(m, d);
}

class ReacherTask : public Task {
public:
    explicit ReacherTask(const TaskConfig& config, Physics physics)
        : Task(std::move(physics), reacher_info(config)) {
        check_arm_model(physics_);
        const char* target[3] = {"target_x", "target_y", "target_z"};
        for (int k = 0; k < 3; ++k) {
            if (physics_.joint_qpos(target[k]) != arm_joint_dim + k)
                throw std::runtime_error("the target slides must follow the arm joints in qpos");
        }
    }

    TaskMap map() const override {
        TaskMap map;
        double lo[3], hi[3];
        reacher_reach_box(lo, hi);
        map.bounds = {lo[0], lo[1], hi[0], hi[1]};
        map.starts = {0.0, model()->body_pos[3 * physics_.body_id("r_shoulder_pan_link") + 1]};
        map.goal[0] = desired_[0];
        map.goal[1] = desired_[1];
        map.goal_radius = arm_threshold;
        return map;
    }

protected:
    static TaskInfo reacher_info(const TaskConfig& config) {
        TaskInfo info = arm_task_info(config, "Reacher3D", "7-DoF arm reaching a target in 3-D", reacher_ctrl_limit,
                                      1e-4, reacher_frame_skip);
        info.obs_dim = 2 * arm_joint_dim + 3;
        info.goal_dim = 3;
        double lo[3], hi[3];
        reacher_reach_box(lo, hi);
        info.goal_low.assign(lo, lo + 3);
        info.goal_high.assign(hi, hi + 3);
        info.subgoal_bound.assign(3, 1.0f);
        return info;
    }

    void begin_episode(bool) override {
        // arm at rest; target = its qpos0 (0, 0.25, 0) + N(0, 0.1^2) per axis
        const mjModel* m = model();
        mjData* d = data();
        for (int k = 0; k < 3; ++k) {
            d->qpos[arm_joint_dim + k] = m->qpos0[arm_joint_dim + k] + 0.1 * rng_.normal_double();
            desired_[k] = float(d->qpos[arm_joint_dim + k]);
        }
    }

    void simulate(const double* action) override { set_ctrl_and_step(model(), data(), action, reacher_frame_skip); }

    void observe() override {
        const mjData* d = data();
        float* o = obs_.data();
        for (int k = 0; k < arm_joint_dim + 3; ++k) *o++ = float(d->qpos[k]);
        for (int k = 0; k < arm_joint_dim; ++k) *o++ = float(d->qvel[k]);
        double ee[3];
        reacher_end_effector(d->qpos, ee);
        for (int k = 0; k < 3; ++k) achieved_[k] = float(ee[k]);
    }

    double goal_distance() const override {
        double ee[3];
        reacher_end_effector(data()->qpos, ee);
        const double goal[3] = {desired_[0], desired_[1], desired_[2]};
        return distance3(ee, goal);
    }
};

class PusherTask : public Task {
public:
    explicit PusherTask(const TaskConfig& config, Physics physics)
        : Task(std::move(physics), pusher_info(config)) {
        check_arm_model(physics_);
        tips_ = physics_.body_id("tips_arm");
        object_ = physics_.body_id("object");
        goal_ = physics_.body_id("goal");
        object_y_ = physics_.joint_qpos("obj_slidey");
        object_x_ = physics_.joint_qpos("obj_slidex");
        goal_y_ = physics_.joint_qpos("goal_slidey");
        goal_x_ = physics_.joint_qpos("goal_slidex");
        const char* free_dofs[4] = {"obj_slidey", "obj_slidex", "goal_slidey", "goal_slidex"};
        for (int k = 0; k < 4; ++k) still_dofs_[k] = physics_.joint_dof(free_dofs[k]);
    }

    TaskMap map() const override {
        TaskMap map;
        double lo[3], hi[3];
        pusher_reach_box(lo, hi);
        map.bounds = {lo[0], lo[1], hi[0], hi[1]};
        map.starts = {0.0, model()->body_pos[3 * physics_.body_id("r_shoulder_pan_link") + 1]};
        const double* obj = data()->xpos + 3 * object_;
        const double r = 0.05;
        map.blocks.push_back({obj[0] - r, obj[1] - r, obj[0] + r, obj[1] + r});
        map.goal[0] = data()->xpos[3 * goal_];
        map.goal[1] = data()->xpos[3 * goal_ + 1];
        map.goal_radius = arm_threshold;
        map.trace_dims[0] = 3;   // the wrist, the second half of the achieved goal
        map.trace_dims[1] = 4;
        return map;
    }

protected:
    static TaskInfo pusher_info(const TaskConfig& config) {
        TaskInfo info = arm_task_info(config, "Pusher", "7-DoF arm pushing an object onto a goal marker",
                                      pusher_ctrl_limit, 1e-3, pusher_frame_skip);
        info.obs_dim = 2 * arm_joint_dim + 6;
        info.goal_dim = 6;
        double lo[3], hi[3];
        pusher_reach_box(lo, hi);
        for (int half = 0; half < 2; ++half) {
            info.goal_low.insert(info.goal_low.end(), lo, lo + 3);
            info.goal_high.insert(info.goal_high.end(), hi, hi + 3);
        }
        info.subgoal_bound.assign(6, 2.0f);
        return info;
    }

    void begin_episode(bool) override {
        // arm at rest; object offset (+0.15 x, -0.25 y) + N(0, 0.025^2); goal marker at rest;
        // velocities U(-0.005, 0.005) except object and marker
        const mjModel* m = model();
        mjData* d = data();
        d->qpos[object_y_] = -0.25 + 0.025 * rng_.normal_double();
        d->qpos[object_x_] = 0.15 + 0.025 * rng_.normal_double();
        d->qpos[goal_y_] = 0;
        d->qpos[goal_x_] = 0;
        for (int k = 0; k < m->nv; ++k) d->qvel[k] = 0.005 * (2.0 * rng_.uniform_double() - 1.0);
        for (int dof : still_dofs_) d->qvel[dof] = 0;

        // desired goal: the object's start position, twice
        mj_kinematics(m, d);
        for (int k = 0; k < 3; ++k) {
            desired_[k] = float(d->xpos[3 * object_ + k]);
            desired_[3 + k] = desired_[k];
        }
    }

    void simulate(const double* action) override {
        set_ctrl_and_step(model(), data(), action, pusher_frame_skip);
        mj_kinematics(model(), data());   // body positions of the new state, for observe()
    }

    void observe() override {
        const mjData* d = data();
        float* o = obs_.data();
        for (int k = 0; k < arm_joint_dim; ++k) *o++ = float(d->qpos[k]);
        for (int k = 0; k < arm_joint_dim; ++k) *o++ = float(d->qvel[k]);
        for (int k = 0; k < 3; ++k) *o++ = float(d->xpos[3 * tips_ + k]);
        for (int k = 0; k < 3; ++k) *o++ = float(d->xpos[3 * object_ + k]);
        for (int k = 0; k < 3; ++k) {
            achieved_[k] = float(d->xpos[3 * goal_ + k]);
            achieved_[3 + k] = float(d->xpos[3 * tips_ + k]);
        }
    }

    double goal_distance() const override { return distance3(data()->xpos + 3 * object_, data()->xpos + 3 * goal_); }

private:
    int tips_ = 0, object_ = 0, goal_ = 0;                    // body ids
    int object_y_ = 0, object_x_ = 0, goal_y_ = 0, goal_x_ = 0;   // qpos indices
    int still_dofs_[4] = {0, 0, 0, 0};                        // object and marker dofs, zero velocity at reset
};

}  // namespace

std::unique_ptr<Task> make_arm_task(const TaskConfig& config) {
    const bool reacher = config.name == "Reacher3D";
    if (!reacher && config.name != "Pusher") return nullptr;
    try {
        const std::string mjcf = !config.xml_path.empty() ? read_text_file(config.xml_path)
                                 : reacher                ? reacher_mjcf()
                                                          : pusher_mjcf();
        const std::string label = config.xml_path.empty() ? "the generated model" : config.xml_path;
        Physics physics = Physics::from_text(mjcf, label);
        if (reacher) return std::make_unique<ReacherTask>(config, std::move(physics));
        return std::make_unique<PusherTask>(config, std::move(physics));
    } catch (const std::runtime_error& e) {
        throw std::runtime_error(config.name + ": " + e.what());
    }
}
