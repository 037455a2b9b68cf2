// The tasks: observation, action and goal sizes and bounds; observation layout; starts and goals;
// rewards, episode ends and the AntMazeW early stop; the Point's kinematic move; AntFall's block
// pushed into the chasm by a scripted force; Reacher3D's end effector against MuJoCo's site;
// Pusher's goals; bad configurations.
#include "env/arm.h"
#include "env/maze.h"
#include "env/task.h"
#include "env/top_view.h"
#include "core/rng.h"
#include "tests/check.h"

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

std::unique_ptr<Task> task_named(const std::string& name, bool image = false) {
    TaskConfig c;
    c.name = name;
    c.image = image;
    return make_task(c);
}

// make_task(config) throws a runtime_error whose message contains want
void check_throws(const TaskConfig& config, const std::string& want) {
    try {
        make_task(config);
    } catch (const std::runtime_error& e) {
        if (std::string(e.what()).find(want) == std::string::npos) {
            std::fprintf(stderr, "message '%s' lacks '%s'\n", e.what(), want.c_str());
            std::exit(1);
        }
        return;
    }
    std::fprintf(stderr, "no exception for task '%s' (wanted '%s')\n", config.name.c_str(), want.c_str());
    std::exit(1);
}

double goal_distance(const Task& t) {
    double s = 0;
    for (int k = 0; k < t.info().goal_dim; ++k) {
        const double e = double(t.achieved_goal()[k]) - double(t.desired_goal()[k]);
        s += e * e;
    }
    return std::sqrt(s);
}

std::vector<float> random_action(const TaskInfo& info, Rng& rng) {
    std::vector<float> a(size_t(info.action_dim));
    for (int k = 0; k < info.action_dim; ++k) a[k] = rng.uniform(info.action_low[k], info.action_high[k]);
    return a;
}

}  // namespace

int main() {
    // sizes and bounds of every task (spec envs.md), with and without the top-down view
    {
        struct Expect {
            const char* name;
            int obs, act, goal, episode, c;
            float action_high, threshold, subgoal;
        } expect[] = {
            {"PointMaze", 7, 2, 2, 500, 10, 1, 2.5f, 10},   {"AntMaze", 30, 8, 2, 500, 10, 30, 2.5f, 10},
            {"AntMazeW", 30, 8, 2, 500, 10, 30, 1, 10},     {"AntPush", 30, 8, 2, 500, 10, 30, 5, 10},
            {"AntFall", 30, 8, 3, 500, 10, 30, 5, 10},      {"AntFourRooms", 30, 8, 2, 1000, 10, 30, 1, 10},
            {"Reacher3D", 17, 7, 3, 100, 5, 20, 0.25f, 1}, {"Pusher", 20, 7, 6, 100, 5, 2, 0.25f, 2},
        };
        CHECK(task_names().size() == sizeof expect / sizeof expect[0]);
        for (const Expect& e : expect) {
            const std::unique_ptr<Task> t = task_named(e.name);
            const TaskInfo& info = t->info();
            CHECK(info.name == e.name && info.obs_dim == e.obs && info.action_dim == e.act && info.goal_dim == e.goal);
            CHECK(info.episode_length == e.episode && info.manager_period == e.c);
            CHECK(info.success_threshold == e.threshold);
            CHECK(int(info.action_low.size()) == e.act && int(info.action_high.size()) == e.act);
            CHECK(info.action_high[0] == e.action_high && info.action_low[0] == -e.action_high);
            CHECK(int(info.goal_low.size()) == e.goal && int(info.subgoal_bound.size()) == e.goal);
            CHECK(info.subgoal_bound[0] == e.subgoal);
            for (int k = 0; k < e.goal; ++k) CHECK(info.goal_low[k] < info.goal_high[k]);
            const bool maze = e.c == 10;
            CHECK(info.relative_subgoals == maze && (info.xy_index[0] == 0) == maze && info.image_offset == -1);
            CHECK(t->model()->nu == (std::string(e.name) == "PointMaze" ? 0 : e.act));
            if (maze) {
                const std::unique_ptr<Task> img = task_named(e.name, true);
                CHECK(img->info().obs_dim == e.obs + 75 && img->info().zero_xy_everywhere);
                CHECK(img->info().image_offset == e.obs - 1);
            }
        }
        const std::unique_ptr<Task> point = task_named("PointMaze");
        CHECK(point->info().action_high[1] == 0.25f && point->info().action_low[1] == -0.25f);
        const std::unique_ptr<Task> fall = task_named("AntFall");
        CHECK(fall->info().subgoal_bound[2] == 0.5f);
        CHECK(task_named("AntMaze")->info().reward == RewardMode::dense);
        CHECK(task_named("AntMazeW")->info().reward == RewardMode::sparse && task_named("AntMazeW")->info().early_stop);
        CHECK(task_named("Reacher3D")->info().reward == RewardMode::sparse);
        CHECK(task_named("Pusher")->info().control_cost == 1e-3f &&
              task_named("Reacher3D")->info().control_cost == 1e-4f);
    }

    // observation layout: Ant qpos 15, qvel 14, view 75, 0.001 * step
    {
        const std::unique_ptr<Task> t = task_named("AntPush", true);
        t->reset(5, false);
        Rng rng(1);
        for (int s = 0; s < 7; ++s) t->step(random_action(t->info(), rng).data());
        const mjData* d = t->data();
        const float* o = t->observation();
        for (int k = 0; k < 15; ++k) CHECK(o[k] == float(d->qpos[k]));
        for (int k = 0; k < 14; ++k) CHECK(o[15 + k] == float(d->qvel[k]));
        CHECK(o[t->info().obs_dim - 1] == float(0.007));
        float view[75];
        const double block[2] = {0 + d->qpos[15], 8 + d->qpos[16]};   // the block's rest centre (0, 8) + slides
        TopView(build_maze_layout(named_maze_grid("Push"), 8)).render(d->qpos[0], d->qpos[1], block, 1, view);
        CHECK(std::memcmp(view, o + 29, sizeof view) == 0);
        CHECK(t->achieved_goal()[0] == float(d->qpos[0]) && t->achieved_goal()[1] == float(d->qpos[1]));
    }

    // the Ant starts at the origin (reset noise U(-0.1, 0.1)); on the platform in AntFall
    {
        const std::unique_ptr<Task> maze = task_named("AntMaze"), fall = task_named("AntFall");
        for (uint64_t seed = 0; seed < 20; ++seed) {
            maze->reset(seed, false);
            fall->reset(seed, true);
            for (const Task* t : {maze.get(), fall.get()}) {
                const double* q = t->data()->qpos;
                CHECK(std::fabs(q[0]) <= 0.1 && std::fabs(q[1]) <= 0.1);
            }
            CHECK(std::fabs(maze->data()->qpos[2] - 0.75) <= 0.1 && std::fabs(fall->data()->qpos[2] - 4.75) <= 0.1);
            CHECK(maze->observation()[29] == 0.0f);
        }
    }

    // goals: training draws and the fixed evaluation goal
    {
        const std::unique_ptr<Task> t = task_named("AntMaze");
        bool varied = false;
        t->reset(100, false);
        const float first = t->desired_goal()[0];
        for (uint64_t seed = 0; seed < 50; ++seed) {
            t->reset(seed, false);
            const float* g = t->desired_goal();
            CHECK(g[0] >= -2 && g[0] <= 10 && g[1] >= -2 && g[1] <= 10);
            varied |= g[0] != first;
            t->reset(seed, true);
            CHECK(t->desired_goal()[0] == 0 && t->desired_goal()[1] == 8);
        }
        CHECK(varied);
        const std::unique_ptr<Task> push = task_named("AntPush"), fall = task_named("AntFall");
        push->reset(3, false);
        fall->reset(3, false);
        CHECK(push->desired_goal()[0] == 0 && push->desired_goal()[1] == 19);
        CHECK(fall->desired_goal()[0] == 0 && fall->desired_goal()[1] == 27 && fall->desired_goal()[2] == 4.5f);
        // four rooms: training goals on free floor, evaluation goal (14, 14)
        const std::unique_ptr<Task> rooms = task_named("AntFourRooms");
        const MazeGrid four = named_maze_grid("FourRooms");   // start (2, 2): centre (2j - 4, 2i - 4)
        for (uint64_t seed = 0; seed < 100; ++seed) {
            rooms->reset(seed, false);
            const float* g = rooms->desired_goal();
            bool on_floor = false;   // within the closed square of a free cell
            for (int i = 0; i < 11; ++i)
                for (int j = 0; j < 11; ++j)
                    on_floor |= four.at(i, j).kind != CellKind::wall && std::fabs(g[0] - (2 * j - 4)) <= 1 &&
                                std::fabs(g[1] - (2 * i - 4)) <= 1;
            CHECK(on_floor);
        }
        rooms->reset(0, true);
        CHECK(rooms->desired_goal()[0] == 14 && rooms->desired_goal()[1] == 14);
        // the W maze: goal (2, 9); the start is the centre (2j - 2, 2i - 2) of some 'r' cell
        const std::unique_ptr<Task> w = task_named("AntMazeW");
        const MazeGrid grid = named_maze_grid("W");
        int distinct = 0;
        double last_x = 1e9;
        for (uint64_t seed = 0; seed < 30; ++seed) {
            w->reset(seed, seed % 2 == 0);
            CHECK(w->desired_goal()[0] == 2 && w->desired_goal()[1] == 9);
            const double x = w->data()->qpos[0], y = w->data()->qpos[1];
            const int j = int(std::lround((x + 2) / 2)), i = int(std::lround((y + 2) / 2));
            CHECK(x == 2.0 * j - 2 && y == 2.0 * i - 2 && grid.at(i, j).kind == CellKind::start);
            distinct += x != last_x;
            last_x = x;
        }
        CHECK(distinct > 5);
    }

    // rewards: dense -distance, sparse -1 / 0; Reacher3D subtracts 1e-4 ||a||^2
    {
        TaskConfig c;
        c.name = "PointMaze";
        const std::unique_ptr<Task> dense = make_task(c);
        c.reward = RewardMode::sparse;
        const std::unique_ptr<Task> sparse = make_task(c);
        dense->reset(2, false);
        sparse->reset(2, false);
        Rng rng(3);
        for (int s = 0; s < 30; ++s) {
            const std::vector<float> a = random_action(dense->info(), rng);
            const StepResult rd = dense->step(a.data()), rs = sparse->step(a.data());
            CHECK_NEAR(rd.reward, -goal_distance(*dense), 1e-5);
            CHECK(rs.reward == (rs.success ? 0.0f : -1.0f) && rs.success == (goal_distance(*sparse) <= 2.5));
        }
        const std::unique_ptr<Task> reacher = task_named("Reacher3D");
        reacher->reset(4, false);
        const std::vector<float> a = {1, -2, 3, 0, 0, 0, 50};   // the last is clipped to 20
        const StepResult r = reacher->step(a.data());
        const double cost = 1e-4 * (1 + 4 + 9 + 400);
        CHECK_NEAR(r.reward, (r.success ? 0.0 : -1.0) - cost, 1e-6);
    }

    // action clipping: an out-of-range action acts as its bound
    {
        const std::unique_ptr<Task> a = task_named("AntMaze"), b = task_named("AntMaze");
        a->reset(9, false);
        b->reset(9, false);
        const std::vector<float> big(8, 500.0f), bound(8, 30.0f);
        a->step(big.data());
        b->step(bound.data());
        CHECK(std::memcmp(a->observation(), b->observation(), 30 * sizeof(float)) == 0);
    }

    // episode ends: at the episode length; AntMazeW stops at the next multiple of 10 after success
    {
        const std::unique_ptr<Task> t = task_named("PointMaze");
        t->reset(1, false);
        const std::vector<float> a = {0.3f, 0.1f};
        for (int s = 1; s <= 500; ++s) CHECK(t->step(a.data()).done == (s == 500));
        TaskConfig c;
        c.name = "PointMaze";
        c.episode_length = 7;
        const std::unique_ptr<Task> short_task = make_task(c);
        for (int s = 1; s <= 7; ++s) CHECK(short_task->step(a.data()).done == (s == 7));

        for (int early : {1, 0}) {
            c.name = "AntMazeW";
            c.episode_length = 0;
            c.early_stop = early ? Switch::task_default : Switch::off;
            const std::unique_ptr<Task> w = make_task(c);
            w->reset(0, true);
            w->data()->qpos[0] = 2.0;   // near the goal (2, 9)
            w->data()->qpos[1] = 8.4;
            const std::vector<float> still(8, 0.0f);
            for (int s = 1; s <= 10; ++s) {
                const StepResult r = w->step(still.data());
                if (s == 1) CHECK(r.success);
                CHECK(r.done == (early && s == 10));
            }
        }
    }

    // the Point: turn by a1, then move 0.2 a0 along the new heading, then one physics step
    {
        const std::unique_ptr<Task> t = task_named("PointMaze");
        t->reset(6, false);
        mjData* d = t->data();
        d->qvel[0] = d->qvel[1] = d->qvel[2] = 0;
        const double x = d->qpos[0], y = d->qpos[1], th = d->qpos[2];
        const std::vector<float> a = {0.5f, -0.2f};
        t->step(a.data());
        const double heading = th + double(-0.2f);
        CHECK_NEAR(d->qpos[2], heading, 1e-12);
        CHECK_NEAR(d->qpos[0], x + 0.2 * 0.5 * std::cos(heading), 1e-9);
        CHECK_NEAR(d->qpos[1], y + 0.2 * 0.5 * std::sin(heading), 1e-9);
    }

    // AntFall: the platform top is at S/2 = 4; a scripted push moves the block into the chasm, where
    // it drops S/2 and its top ends flush with the platform
    {
        const std::unique_ptr<Task> t = task_named("AntFall");
        t->reset(3, false);
        const mjModel* m = t->model();
        mjData* d = t->data();
        for (int g = 0; g < m->ngeom; ++g) {
            const char* name = mj_id2name(m, mjOBJ_GEOM, g);
            if (name && std::strncmp(name, "elevated_", 9) == 0)
                CHECK(m->geom_pos[3 * g + 2] + m->geom_size[3 * g + 2] == 4);
        }
        const int body = mj_name2id(m, mjOBJ_BODY, "block_2_2");
        const int qy = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "block_2_2_y")];
        const int qz = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "block_2_2_z")];
        const std::vector<float> still(8, 0.0f);
        // unpushed, the block rests on the platform
        for (int s = 0; s < 20; ++s) t->step(still.data());
        CHECK(std::fabs(d->qpos[qy]) < 0.01 && std::fabs(d->qpos[qz]) < 0.02);
        // push +y until the block is over the chasm cell (8, 16), then let it fall
        for (int s = 0; s < 60; ++s) {
            d->xfrc_applied[6 * body + 1] = d->qpos[qy] < 7.9 ? 0.5 : 0.0;
            t->step(still.data());
        }
        CHECK(d->qpos[qy] > 7.8 && d->qpos[qy] < 8.1);
        CHECK(std::fabs(d->qpos[qz] + 4) < 0.05);
        const double top = d->xpos[3 * body + 2] + m->geom_size[3 * m->body_geomadr[body] + 2];
        CHECK(std::fabs(top - 4) < 0.05);
        CHECK(d->qpos[2] > 4);   // the Ant is still on the platform
    }

    // Reacher3D: the analytic end effector is MuJoCo's "fingertip" site, over the joint ranges
    {
        const std::unique_ptr<Task> t = task_named("Reacher3D");
        const mjModel* m = t->model();
        mjData* d = t->data();
        const int site = mj_name2id(m, mjOBJ_SITE, "fingertip");
        CHECK(site >= 0);
        Rng rng(11);
        for (int trial = 0; trial < 200; ++trial) {
            for (int j = 0; j < 7; ++j) {
                const bool limited = m->jnt_limited[j];
                const double lo = limited ? m->jnt_range[2 * j] : -M_PI, hi = limited ? m->jnt_range[2 * j + 1] : M_PI;
                d->qpos[j] = lo + (hi - lo) * rng.uniform_double();
            }
            mj_forward(m, d);
            double ee[3];
            reacher_end_effector(d->qpos, ee);
            for (int k = 0; k < 3; ++k) CHECK_NEAR(ee[k], d->site_xpos[3 * site + k], 1e-12);
        }
        // during an episode: achieved goal = the site, desired goal = the target body
        t->reset(12, false);
        Rng actions(13);
        for (int s = 0; s < 50; ++s) t->step(random_action(t->info(), actions).data());
        mj_forward(m, d);
        const int target = mj_name2id(m, mjOBJ_BODY, "target");
        for (int k = 0; k < 3; ++k) {
            CHECK_NEAR(t->achieved_goal()[k], d->site_xpos[3 * site + k], 1e-6);
            CHECK_NEAR(t->desired_goal()[k], d->xpos[3 * target + k], 1e-6);
        }
        // target draws: (0, 0.25, 0) + N(0, 0.1^2) per axis (mean within 5 standard errors)
        double sum[3] = {0, 0, 0};
        const int n = 400;
        for (int e = 0; e < n; ++e) {
            t->reset(uint64_t(100 + e), false);
            for (int k = 0; k < 3; ++k) sum[k] += t->desired_goal()[k];
        }
        const double se5 = 5 * 0.1 / std::sqrt(double(n));
        CHECK_NEAR(sum[0] / n, 0, se5);
        CHECK_NEAR(sum[1] / n, 0.25, se5);
        CHECK_NEAR(sum[2] / n, 0, se5);
    }

    // Pusher: desired = (object start, object start); achieved = (goal marker, wrist)
    {
        const std::unique_ptr<Task> t = task_named("Pusher");
        t->reset(21, false);
        const float* dg = t->desired_goal();
        CHECK_NEAR(dg[0], 0.6, 0.1);
        CHECK_NEAR(dg[1], -0.3, 0.1);
        CHECK_NEAR(dg[2], -0.275, 1e-6);
        for (int k = 0; k < 3; ++k) CHECK(dg[k] == dg[3 + k]);
        Rng rng(22);
        for (int s = 0; s < 30; ++s) t->step(random_action(t->info(), rng).data());
        const mjModel* m = t->model();
        const mjData* d = t->data();
        const int tips = mj_name2id(m, mjOBJ_BODY, "tips_arm"), object = mj_name2id(m, mjOBJ_BODY, "object");
        const float* ag = t->achieved_goal();
        const double marker[3] = {0.45, -0.05, -0.323};
        for (int k = 0; k < 3; ++k) {
            CHECK_NEAR(ag[k], marker[k], 1e-6);
            CHECK(ag[3 + k] == float(d->xpos[3 * tips + k]));
            CHECK(t->observation()[14 + k] == float(d->xpos[3 * tips + k]));
            CHECK(t->observation()[17 + k] == float(d->xpos[3 * object + k]));
            CHECK(t->desired_goal()[k] == dg[k]);
        }
    }

    // bad configurations
    {
        TaskConfig c;
        c.name = "AntMazeX";
        check_throws(c, "unknown task 'AntMazeX'");
        c.name = "Reacher3D";
        c.image = true;
        check_throws(c, "maze tasks only");
        c.name = "AntMaze";
        c.image = false;
        c.xml_path = "/nonexistent/model.xml";
        check_throws(c, "cannot read '/nonexistent/model.xml'");
        c.xml_path = "/tmp/hidi_test_env_tasks_bad.xml";
        write_text_file(c.xml_path, "<mujoco><worldbody><geom type=\"sphere\"/></worldbody>");
        check_throws(c, "MuJoCo cannot compile");
        write_text_file(c.xml_path, task_named("Reacher3D")->mjcf());
        check_throws(c, "the model has no joint named 'root'");
        std::remove(c.xml_path.c_str());

        std::string error;
        TaskConfig p;
        CHECK(!parse_task_flag(p, "--env", "Nope", &error) && error.find("unknown task 'Nope'") != std::string::npos);
        CHECK(!parse_task_flag(p, "--reward", "medium", &error) &&
              error.find("dense, sparse or default") != std::string::npos);
        CHECK(!parse_task_flag(p, "--stochastic", "abc", &error) && !parse_task_flag(p, "--stochastic", "-1", &error));
        CHECK(!parse_task_flag(p, "--episode-length", "2.5", &error) && !parse_task_flag(p, "--bogus", "1", &error));
        CHECK(parse_task_flag(p, "--env", "AntFall", &error) && parse_task_flag(p, "stochastic", "0.05", &error));
        CHECK(parse_task_flag(p, "--image", "", &error) && parse_task_flag(p, "--reward", "sparse", &error));
        CHECK(p.name == "AntFall" && p.stochastic_sigma == 0.05 && p.image && p.reward == RewardMode::sparse);
        // every option written out reads back to the same configuration
        TaskConfig q;
        q.name = "AntMazeW";
        q.reward = RewardMode::dense;
        q.stochastic_sigma = 0.1;
        q.manual_collision = false;
        q.episode_length = 321;
        q.early_stop = Switch::off;
        q.xml_path = "/tmp/some model.xml";
        for (const TaskConfig& original : {q, TaskConfig()}) {
            TaskConfig back;
            back.image = true;
            back.name = "Pusher";
            for (const auto& kv : task_config_entries(original))
                CHECK(parse_task_flag(back, kv.first, kv.second, &error));
            CHECK(back.name == original.name && back.reward == original.reward && back.image == original.image);
            CHECK(back.stochastic_sigma == original.stochastic_sigma &&
                  back.manual_collision == original.manual_collision);
            CHECK(back.episode_length == original.episode_length && back.early_stop == original.early_stop);
            CHECK(back.xml_path == original.xml_path);
        }
        bool takes_value = true;
        CHECK(is_task_flag("--image", &takes_value) && !takes_value);
        CHECK(is_task_flag("--stochastic", &takes_value) && takes_value && !is_task_flag("--seed", &takes_value));
    }
    std::printf("test_env_tasks: ok\n");
    return 0;
}
