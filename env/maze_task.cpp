#include "env/maze_task.h"

#include "env/ant.h"
#include "env/maze.h"
#include "env/point.h"
#include "env/top_view.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace {

enum class Agent { ant, point };
enum class GoalSampling { fixed, uniform_box, free_cells };

// one row of the envs.md task table
struct MazeTaskSpec {
    const char* name;
    const char* description;
    Agent agent;
    const char* grid;
    double scale;                // S
    int goal_dim;                // 2 (x, y) or 3 (x, y, z)
    GoalSampling train_goals;
    double box_low, box_high;    // uniform_box: x and y uniform in [low, high]
    double eval_goal[3];         // also the training goal when train_goals is fixed
    bool random_start;           // start at a uniformly drawn 'r' cell
    double threshold;
    int episode_length;
    RewardMode reward;
    bool early_stop;
};

const MazeTaskSpec maze_specs[] = {
    {"PointMaze", "Point in the U maze, S=4", Agent::point, "U", 4, 2, GoalSampling::uniform_box, -2, 10,
     {0, 8, 0}, false, 2.5, 500, RewardMode::dense, false},
    {"AntMaze", "Ant in the U maze, S=4", Agent::ant, "U", 4, 2, GoalSampling::uniform_box, -2, 10, {0, 8, 0},
     false, 2.5, 500, RewardMode::dense, false},
    {"AntMazeW", "Ant in the W maze, S=2, random start", Agent::ant, "W", 2, 2, GoalSampling::fixed, 0, 0,
     {2, 9, 0}, true, 1.0, 500, RewardMode::sparse, true},
    {"AntPush", "Ant in the Push maze with a movable block, S=8", Agent::ant, "Push", 8, 2, GoalSampling::fixed, 0,
     0, {0, 19, 0}, false, 5, 500, RewardMode::dense, false},
    {"AntFall", "Ant on the elevated Fall maze with a chasm and a block, S=8", Agent::ant, "Fall", 8, 3,
     GoalSampling::fixed, 0, 0, {0, 27, 4.5}, false, 5, 500, RewardMode::dense, false},
    {"AntFourRooms", "Ant in the four-rooms maze, S=2", Agent::ant, "FourRooms", 2, 2, GoalSampling::free_cells, 0,
     0, {14, 14, 0}, false, 1.0, 1000, RewardMode::dense, false},
};

constexpr double subgoal_xy_bound = 10;
constexpr double subgoal_z_bound = 0.5;
constexpr int maze_manager_period = 10;

bool is_free_floor(CellKind k) { return k == CellKind::free || k == CellKind::start || k == CellKind::goal; }

TaskInfo maze_task_info(const MazeTaskSpec& spec, const TaskConfig& config, const MazeLayout& maze) {
    TaskInfo info;
    info.name = spec.name;
    info.description = spec.description;
    const bool ant = spec.agent == Agent::ant;
    const int agent_dims = ant ? ant_qpos_dim + ant_qvel_dim : point_qpos_dim + point_qvel_dim;
    info.obs_dim = agent_dims + (config.image ? top_view_dim : 0) + 1;
    info.action_dim = ant ? ant_action_dim : point_action_dim;
    if (ant) {
        info.action_low.assign(ant_action_dim, float(-ant_ctrl_limit));
        info.action_high.assign(ant_action_dim, float(ant_ctrl_limit));
    } else {
        info.action_low = {float(-point_speed_limit), float(-point_turn_limit)};
        info.action_high = {float(point_speed_limit), float(point_turn_limit)};
    }

    // goal box: the cells that are not walls; z from the floor to 1 above the platforms
    info.goal_dim = spec.goal_dim;
    double lo[2] = {1e30, 1e30}, hi[2] = {-1e30, -1e30};
    for (int i = 0; i < maze.grid.rows; ++i) {
        for (int j = 0; j < maze.grid.cols; ++j) {
            if (maze.grid.at(i, j).kind == CellKind::wall) continue;
            const double c[2] = {maze.cell_x(j), maze.cell_y(i)};
            for (int k = 0; k < 2; ++k) {
                lo[k] = std::min(lo[k], c[k] - maze.scale / 2);
                hi[k] = std::max(hi[k], c[k] + maze.scale / 2);
            }
        }
    }
    info.goal_low = {float(lo[0]), float(lo[1])};
    info.goal_high = {float(hi[0]), float(hi[1])};
    info.subgoal_bound = {float(subgoal_xy_bound), float(subgoal_xy_bound)};
    if (spec.goal_dim == 3) {
        info.goal_low.push_back(0.0f);
        info.goal_high.push_back(float(maze.height_offset + 1.0));
        info.subgoal_bound.push_back(float(subgoal_z_bound));
    }

    info.manager_period = maze_manager_period;
    info.relative_subgoals = true;
    info.xy_index[0] = 0;
    info.xy_index[1] = 1;
    info.zero_xy_everywhere = config.image;
    info.image_offset = config.image ? agent_dims : -1;
    info.episode_length = config.episode_length > 0 ? config.episode_length : spec.episode_length;
    info.success_threshold = float(spec.threshold);
    info.reward = config.reward == RewardMode::task_default ? spec.reward : config.reward;
    info.control_cost = 0;
    info.early_stop = config.early_stop == Switch::task_default ? spec.early_stop : config.early_stop == Switch::on;
    info.stochastic_sigma = float(config.stochastic_sigma);
    info.physics_steps = ant ? ant_frame_skip : point_frame_skip;
    return info;
}

class MazeTask : public Task {
public:
    MazeTask(const MazeTaskSpec& spec, const TaskConfig& config, MazeLayout maze, Physics physics)
        : Task(std::move(physics), maze_task_info(spec, config, maze)),
          spec_(spec),
          maze_(std::move(maze)),
          view_(maze_),
          manual_collision_(config.manual_collision),
          image_(config.image) {
        const bool ant = spec.agent == Agent::ant;
        qpos_dim_ = ant ? ant_qpos_dim : point_qpos_dim;
        qvel_dim_ = ant ? ant_qvel_dim : point_qvel_dim;
        check_model(ant);

        // block slide joints, and the cells starts and goals are drawn from
        for (const MazeBlock& b : maze_.blocks) {
            BlockJoints j;
            j.x = (b.axes & block_axis_x) ? physics_.joint_qpos((b.name + "_x").c_str()) : -1;
            j.y = (b.axes & block_axis_y) ? physics_.joint_qpos((b.name + "_y").c_str()) : -1;
            block_joints_.push_back(j);
        }
        block_xy_.assign(2 * maze_.blocks.size(), 0.0);
        for (int i = 0; i < maze_.grid.rows; ++i) {
            for (int j = 0; j < maze_.grid.cols; ++j) {
                const CellKind k = maze_.grid.at(i, j).kind;
                if (k == CellKind::start) start_cells_.push_back({maze_.cell_x(j), maze_.cell_y(i)});
                if (is_free_floor(k)) free_cells_.push_back({maze_.cell_x(j), maze_.cell_y(i)});
            }
        }
    }

    TaskMap map() const override {
        TaskMap map;
        const double S = maze_.scale;
        map.bounds = {maze_.x_min, maze_.y_min, maze_.x_max, maze_.y_max};
        for (int i = 0; i < maze_.grid.rows; ++i) {
            for (int j = 0; j < maze_.grid.cols; ++j) {
                const CellKind k = maze_.grid.at(i, j).kind;
                const MapRect cell = {maze_.cell_x(j) - S / 2, maze_.cell_y(i) - S / 2, maze_.cell_x(j) + S / 2,
                                      maze_.cell_y(i) + S / 2};
                if (k == CellKind::wall) map.walls.push_back(cell);
                if (k == CellKind::chasm) map.chasms.push_back(cell);
            }
        }
        for (size_t b = 0; b < maze_.blocks.size(); ++b) {
            const MazeBox& box = maze_.blocks[b].box;
            double xy[2];
            block_centre(b, xy);
            map.blocks.push_back({xy[0] - box.half[0], xy[1] - box.half[1], xy[0] + box.half[0], xy[1] + box.half[1]});
        }
        if (spec_.random_start) {
            for (const CellCentre& c : start_cells_) map.starts.insert(map.starts.end(), {c.x, c.y});
        } else {
            map.starts = {0.0, 0.0};
        }
        map.goal[0] = spec_.eval_goal[0];
        map.goal[1] = spec_.eval_goal[1];
        map.goal_radius = spec_.threshold;
        return map;
    }

protected:
    void begin_episode(bool eval) override {
        const mjModel* m = model();
        mjData* d = data();
        // the agent's dofs: qpos0 + U(-0.1, 0.1), qvel 0.1 N(0, 1); block dofs at rest
        for (int k = 0; k < m->nq; ++k)
            d->qpos[k] = m->qpos0[k] + (k < qpos_dim_ ? 0.1 * (2.0 * rng_.uniform_double() - 1.0) : 0.0);
        for (int k = 0; k < m->nv; ++k) d->qvel[k] = k < qvel_dim_ ? 0.1 * rng_.normal_double() : 0.0;
        if (spec_.random_start) {
            const CellCentre& c = start_cells_[rng_.below(start_cells_.size())];
            d->qpos[0] = c.x;
            d->qpos[1] = c.y;
        }

        // the goal
        double goal[3] = {spec_.eval_goal[0], spec_.eval_goal[1], spec_.eval_goal[2]};
        if (!eval && spec_.train_goals == GoalSampling::uniform_box) {
            for (int k = 0; k < 2; ++k)
                goal[k] = spec_.box_low + (spec_.box_high - spec_.box_low) * rng_.uniform_double();
        } else if (!eval && spec_.train_goals == GoalSampling::free_cells) {
            const CellCentre& c = free_cells_[rng_.below(free_cells_.size())];
            goal[0] = c.x + maze_.scale * (rng_.uniform_double() - 0.5);
            goal[1] = c.y + maze_.scale * (rng_.uniform_double() - 0.5);
        }
        for (int k = 0; k < info_.goal_dim; ++k) desired_[k] = float(goal[k]);
    }

    void simulate(const double* action) override {
        const mjModel* m = model();
        mjData* d = data();
        const double old_x = d->qpos[0], old_y = d->qpos[1];

        // physics
        if (spec_.agent == Agent::ant) {
            for (int k = 0; k < ant_action_dim; ++k) d->ctrl[k] = action[k];
            for (int s = 0; s < ant_frame_skip; ++s) mj_step(m, d);
        } else {
            point_move(d, action);
            mj_step(m, d);
        }

        // --stochastic noise on x, y, then manual collision
        if (info_.stochastic_sigma > 0) {
            d->qpos[0] += info_.stochastic_sigma * rng_.normal_double();
            d->qpos[1] += info_.stochastic_sigma * rng_.normal_double();
        }
        if (manual_collision_ && maze_.in_wall(d->qpos[0], d->qpos[1])) {
            d->qpos[0] = old_x;
            d->qpos[1] = old_y;
            mj_forward(m, d);
        }
    }

    void observe() override {
        const mjData* d = data();
        float* o = obs_.data();
        for (int k = 0; k < qpos_dim_; ++k) *o++ = float(d->qpos[k]);
        for (int k = 0; k < qvel_dim_; ++k) *o++ = float(d->qvel[k]);
        if (image_) {
            for (size_t b = 0; b < maze_.blocks.size(); ++b) block_centre(b, &block_xy_[2 * b]);
            view_.render(d->qpos[0], d->qpos[1], block_xy_.data(), int(maze_.blocks.size()), o);
            o += top_view_dim;
        }
        *o = float(0.001 * double(steps_));
        for (int k = 0; k < info_.goal_dim; ++k) achieved_[k] = float(d->qpos[k]);
    }

    double goal_distance() const override {
        const mjData* d = data();
        double sum = 0;
        for (int k = 0; k < info_.goal_dim; ++k) {
            const double e = d->qpos[k] - double(desired_[k]);
            sum += e * e;
        }
        return std::sqrt(sum);
    }

private:
    struct BlockJoints {
        int x, y;   // qpos index of the x and y slides, -1 when the block cannot move that way
    };
    struct CellCentre {
        double x, y;
    };

    // block b's current x, y: its rest centre moved by its slides; xy (2)
    void block_centre(size_t b, double* xy) const {
        const double* q = data()->qpos;
        xy[0] = maze_.blocks[b].box.center[0] + (block_joints_[b].x < 0 ? 0.0 : q[block_joints_[b].x]);
        xy[1] = maze_.blocks[b].box.center[1] + (block_joints_[b].y < 0 ? 0.0 : q[block_joints_[b].y]);
    }

    // the model (generated, or a user's file) must have the agent's joints where the task reads them
    void check_model(bool ant) const {
        const mjModel* m = model();
        bool ok;
        if (ant)
            ok = physics_.joint_qpos("root") == 0 && m->jnt_type[0] == mjJNT_FREE && m->nu == ant_action_dim;
        else
            ok = physics_.joint_qpos("ballx") == 0 && physics_.joint_qpos("bally") == 1 &&
                 physics_.joint_qpos("rot") == 2;
        ok = ok && m->nq >= qpos_dim_ && m->nv >= qvel_dim_;
        if (!ok)
            throw std::runtime_error(std::string("the model is not a ") + (ant ? "Ant" : "Point") +
                                     " maze model: the agent's joints must come first" +
                                     (ant ? " and it needs 8 actuators" : ""));
    }

    const MazeTaskSpec& spec_;
    MazeLayout maze_;
    TopView view_;
    bool manual_collision_;
    bool image_;
    int qpos_dim_ = 0;
    int qvel_dim_ = 0;
    std::vector<BlockJoints> block_joints_;
    std::vector<double> block_xy_;   // (num_blocks x 2) scratch for the view
    std::vector<CellCentre> start_cells_;
    std::vector<CellCentre> free_cells_;
};

}  // namespace

std::unique_ptr<Task> make_maze_task(const TaskConfig& config) {
    for (const MazeTaskSpec& spec : maze_specs) {
        if (config.name != spec.name) continue;
        MazeLayout maze = build_maze_layout(named_maze_grid(spec.grid), spec.scale);
        try {
            const std::string mjcf = config.xml_path.empty()
                                         ? (spec.agent == Agent::ant ? ant_mjcf(maze) : point_mjcf(maze))
                                         : read_text_file(config.xml_path);
            const std::string label = config.xml_path.empty() ? "the generated model" : config.xml_path;
            return std::make_unique<MazeTask>(spec, config, std::move(maze), Physics::from_text(mjcf, label));
        } catch (const std::runtime_error& e) {
            throw std::runtime_error(std::string(spec.name) + ": " + e.what());
        }
    }
    return nullptr;
}
