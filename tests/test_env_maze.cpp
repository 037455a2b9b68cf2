// Maze builder: cell centres and wall boxes of the U, W and FourRooms grids against values worked
// out by hand; Push and Fall blocks and platforms; grid parse errors; the compiled MJCF; the
// top-down view against a brute-force area-overlap reference.
#include "env/ant.h"
#include "env/maze.h"
#include "env/physics.h"
#include "env/top_view.h"
#include "core/rng.h"
#include "tests/check.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace {

int count_kind(const MazeGrid& g, CellKind k) {
    int n = 0;
    for (const MazeCell& c : g.cells) n += c.kind == k;
    return n;
}

// the wall box at cell (i, j), which must exist
const MazeBox& wall_at(const MazeLayout& m, double x, double y) {
    for (const MazeBox& w : m.walls)
        if (w.center[0] == x && w.center[1] == y) return w;
    std::fprintf(stderr, "no wall centred at (%g, %g)\n", x, y);
    std::exit(1);
}

// area of the intersection of two axis-aligned squares of side s centred at a and b
double overlap(double ax, double ay, double bx, double by, double s) {
    const double ox = std::max(0.0, s - std::fabs(ax - bx)), oy = std::max(0.0, s - std::fabs(ay - by));
    return ox * oy;
}

// reference view: each view cell is the cell-sized square at offset ((c-2) S, (r-2) S) from the
// robot; it holds the overlapped area fraction of every object square
void reference_view(const std::vector<double>& objects /* (n x 3) x, y, channel */, double rx, double ry, double S,
                    float* out) {
    for (int r = 0; r < 5; ++r)
        for (int c = 0; c < 5; ++c)
            for (int ch = 0; ch < 3; ++ch) {
                double a = 0;
                for (size_t k = 0; k < objects.size(); k += 3)
                    if (int(objects[k + 2]) == ch)
                        a += overlap(rx + (c - 2) * S, ry + (r - 2) * S, objects[k], objects[k + 1], S) / (S * S);
                out[(r * 5 + c) * 3 + ch] = float(a);
            }
}

std::vector<double> maze_objects(const MazeLayout& m, const double* block_xy) {
    std::vector<double> objects;
    for (int i = 0; i < m.grid.rows; ++i)
        for (int j = 0; j < m.grid.cols; ++j) {
            const CellKind k = m.grid.at(i, j).kind;
            if (k == CellKind::wall) objects.insert(objects.end(), {m.cell_x(j), m.cell_y(i), 0.0});
            if (k == CellKind::chasm) objects.insert(objects.end(), {m.cell_x(j), m.cell_y(i), 1.0});
        }
    for (size_t b = 0; b < m.blocks.size(); ++b)
        objects.insert(objects.end(), {block_xy[2 * b], block_xy[2 * b + 1], 2.0});
    return objects;
}

void check_view_against_reference(const MazeLayout& m, uint64_t seed) {
    TopView view(m);
    Rng rng(seed);
    float got[75], want[75];
    for (int trial = 0; trial < 200; ++trial) {
        const double x = m.x_min + (m.x_max - m.x_min) * rng.uniform_double();
        const double y = m.y_min + (m.y_max - m.y_min) * rng.uniform_double();
        std::vector<double> blocks;
        for (const MazeBlock& b : m.blocks)
            blocks.insert(blocks.end(), {b.box.center[0] + m.scale * (rng.uniform_double() - 0.5),
                                         b.box.center[1] + m.scale * (rng.uniform_double() - 0.5)});
        view.render(x, y, blocks.data(), int(m.blocks.size()), got);
        reference_view(maze_objects(m, blocks.data()), x, y, m.scale, want);
        for (int k = 0; k < 75; ++k) CHECK_NEAR(got[k], want[k], 1e-5);
    }
}

}  // namespace

int main() {
    // U maze, S = 4: start (1, 1); centre (4(j-1), 4(i-1)); 18 walls 4 x 4 x 2 on the floor
    {
        const MazeLayout m = build_maze_layout(named_maze_grid("U"), 4.0);
        CHECK(m.grid.rows == 5 && m.grid.cols == 5);
        CHECK(m.start_row == 1 && m.start_col == 1);
        CHECK(m.cell_x(0) == -4 && m.cell_y(0) == -4);
        CHECK(m.cell_x(3) == 8 && m.cell_y(3) == 8);
        CHECK(m.cell_x(1) == 0 && m.cell_y(1) == 0);
        CHECK(m.walls.size() == 18 && m.platforms.empty() && m.blocks.empty() && !m.elevated);
        const MazeBox& inner = wall_at(m, 4, 4);   // cell (2, 2)
        CHECK(inner.center[2] == 1 && inner.half[0] == 2 && inner.half[1] == 2 && inner.half[2] == 1);
        wall_at(m, 0, 4);                          // cell (2, 1)
        wall_at(m, -4, -4);
        wall_at(m, 12, 12);
        CHECK(m.in_wall(0, 4) && m.in_wall(4, 4) && m.in_wall(-3, 0));
        CHECK(!m.in_wall(0, 0) && !m.in_wall(8, 4) && !m.in_wall(0, 8) && !m.in_wall(9.9, 9.9));
        CHECK(m.in_wall(2, 2));        // corner of cell (2, 1): bounds included
        CHECK(m.in_wall(-2, 1.99));    // face of cell (1, 0)
        CHECK(!m.in_wall(-1.99, 1.99));
        CHECK(m.x_min == -6 && m.x_max == 14 && m.y_min == -6 && m.y_max == 14);
        CHECK(std::string(maze_default_solimp(m)) == ".8 .8 .01");
    }
    // W maze, S = 2: start (1, 1); centre (2j - 2, 2i - 2); 48 walls 2 x 2 x 1
    {
        const MazeLayout m = build_maze_layout(named_maze_grid("W"), 2.0);
        CHECK(m.grid.rows == 10 && m.grid.cols == 10);
        CHECK(m.start_row == 1 && m.start_col == 1);
        CHECK(count_kind(m.grid, CellKind::start) == 8 * 4 + 2 * 2 + 7 * 2);
        CHECK(m.walls.size() == 48);
        const MazeBox& w = wall_at(m, 10, 4);      // row 3, column 6
        CHECK(w.center[2] == 0.5 && w.half[0] == 1 && w.half[1] == 1 && w.half[2] == 0.5);
        wall_at(m, 2, 10);                         // row 6, column 2
        CHECK(!m.in_wall(0, 6) && !m.in_wall(12, 4) && !m.in_wall(2, 8.99));
        CHECK(m.in_wall(2, 9));                    // the goal (2, 9) lies on the face of wall (6, 2)
        CHECK(m.cell_x(9) == 16 && m.cell_y(9) == 16);
    }
    // FourRooms, S = 2: start (2, 2); centre (2j - 4, 2i - 4); goal cell (9, 9) at (14, 14); 53 walls
    {
        const MazeLayout m = build_maze_layout(named_maze_grid("FourRooms"), 2.0);
        CHECK(m.grid.rows == 11 && m.grid.cols == 11);
        CHECK(m.start_row == 2 && m.start_col == 2);
        CHECK(m.grid.at(9, 9).kind == CellKind::goal);
        CHECK(m.cell_x(9) == 14 && m.cell_y(9) == 14);
        CHECK(m.walls.size() == 53);
        wall_at(m, 6, 6);     // cell (5, 5): the centre of the cross
        wall_at(m, 6, -4);    // cell (0, 5)
        CHECK(!m.in_wall(0, 6) && !m.in_wall(12, 6) && !m.in_wall(6, 2) && !m.in_wall(6, 12));   // four doors
        CHECK(m.in_wall(6, 0) && m.in_wall(2, 6));
    }
    // Push, S = 8: an XY block at cell (2, 2) = (0, 8), mass 0.0002, not shrunk; solimp changes
    {
        const MazeLayout m = build_maze_layout(named_maze_grid("Push"), 8.0);
        CHECK(m.blocks.size() == 1 && !m.elevated);
        const MazeBlock& b = m.blocks[0];
        CHECK(b.axes == (block_axis_x | block_axis_y) && !b.can_fall && b.mass == 0.0002);
        CHECK(b.box.center[0] == 0 && b.box.center[1] == 8 && b.box.center[2] == 2);
        CHECK(b.box.half[0] == 4 && b.box.half[1] == 4 && b.box.half[2] == 2);
        wall_at(m, 8, 0);
        CHECK(std::string(maze_default_solimp(m)) == ".995 .995 .01");
    }
    // Fall, S = 8: elevated by 4; 22 platforms with top at S/2; walls 4..8; YZ block 0.99-shrunk
    {
        const MazeLayout m = build_maze_layout(named_maze_grid("Fall"), 8.0);
        CHECK(m.elevated && m.height_offset == 4);
        CHECK(m.platforms.size() == 22 && m.walls.size() == 16);
        for (const MazeBox& p : m.platforms) CHECK(p.center[2] + p.half[2] == 4);
        for (const MazeBox& w : m.walls) CHECK(w.center[2] - w.half[2] == 4 && w.center[2] + w.half[2] == 8);
        const MazeBlock& b = m.blocks[0];
        CHECK(b.can_fall && b.mass == 0.001 && b.axes == (block_axis_y | block_axis_z));
        CHECK(b.box.center[0] == 8 && b.box.center[1] == 8 && b.box.center[2] == 6);
        CHECK_NEAR(b.box.half[0], 3.96, 1e-12);
        CHECK(b.box.half[2] == 2);
        CHECK(m.grid.at(3, 1).kind == CellKind::chasm && m.grid.at(3, 2).kind == CellKind::chasm);
    }
    // parse errors
    {
        MazeGrid g;
        std::string error;
        CHECK(!parse_maze_grid({"1 1 1", "1 q 1"}, &g, &error) && error.find("'q'") != std::string::npos);
        CHECK(!parse_maze_grid({"1 1 1", "1 r"}, &g, &error) && error.find("expected 3") != std::string::npos);
        CHECK(!parse_maze_grid({"1 1 1", "1 0 1"}, &g, &error) && error.find("start") != std::string::npos);
        CHECK(parse_maze_grid({"1 1 1", "1 r XZ", "1 -1 g"}, &g, &error));
        CHECK(g.at(1, 2).kind == CellKind::block && g.at(1, 2).block_axes == (block_axis_x | block_axis_z));
        CHECK(g.at(2, 1).kind == CellKind::chasm && g.at(2, 2).kind == CellKind::goal);
    }
    // the compiled Fall model: platforms, walls and block joints where the layout puts them
    {
        const MazeLayout m = build_maze_layout(named_maze_grid("Fall"), 8.0);
        Physics p = Physics::from_text(ant_mjcf(m), "Fall");
        const mjModel* model = p.model();
        const int platform = mj_name2id(model, mjOBJ_GEOM, "elevated_2_1");
        CHECK(platform >= 0);
        CHECK(model->geom_pos[3 * platform + 2] + model->geom_size[3 * platform + 2] == 4);
        const int wall = mj_name2id(model, mjOBJ_GEOM, "wall_0_0");
        CHECK(wall >= 0 && model->geom_pos[3 * wall] == -8 && model->geom_pos[3 * wall + 1] == -8 &&
              model->geom_pos[3 * wall + 2] == 6);
        CHECK(model->body_pos[3 * p.body_id("torso") + 2] == 4.75);
        const int y = mj_name2id(model, mjOBJ_JOINT, "block_2_2_y"), z = mj_name2id(model, mjOBJ_JOINT, "block_2_2_z");
        CHECK(y >= 0 && z >= 0 && model->jnt_limited[y] && model->jnt_limited[z]);
        CHECK(model->jnt_range[2 * y] == -8 && model->jnt_range[2 * y + 1] == 8);
        CHECK(model->jnt_range[2 * z] == -4 && model->jnt_range[2 * z + 1] == 0);
        CHECK(mj_name2id(model, mjOBJ_JOINT, "block_2_2_x") < 0);
        CHECK(p.joint_qpos("root") == 0 && p.joint_qpos("block_2_2_y") == ant_qpos_dim);
        CHECK(model->nu == ant_action_dim && model->opt.timestep == 0.02 && model->opt.integrator == mjINT_RK4);
        const int geom = mj_name2id(model, mjOBJ_GEOM, "torso_geom");
        CHECK(model->geom_solimp[mjNIMP * geom] == 0.995);
    }
    // the compiled Push model: unlimited block slides
    {
        Physics p = Physics::from_text(ant_mjcf(build_maze_layout(named_maze_grid("Push"), 8.0)), "Push");
        const int x = mj_name2id(p.model(), mjOBJ_JOINT, "block_2_2_x");
        CHECK(x >= 0 && !p.model()->jnt_limited[x]);
        CHECK(p.model()->body_mass[p.body_id("block_2_2")] == 0.0002);
    }
    // top-down view: the robot at its cell centre sees the grid around it, cell for cell
    {
        const MazeLayout m = build_maze_layout(named_maze_grid("U"), 4.0);
        TopView view(m);
        float img[75];
        view.render(0, 0, nullptr, 0, img);
        for (int r = 0; r < 5; ++r)
            for (int c = 0; c < 5; ++c) {
                const int i = r - 1, j = c - 1;   // grid cell under view cell (r, c)
                const bool wall = i >= 0 && j >= 0 && i < 5 && j < 5 && m.grid.at(i, j).kind == CellKind::wall;
                CHECK(img[(r * 5 + c) * 3] == (wall ? 1.0f : 0.0f));
                CHECK(img[(r * 5 + c) * 3 + 1] == 0 && img[(r * 5 + c) * 3 + 2] == 0);
            }
        // a quarter cell to the right: wall (1, 0) covers 1/4 of view (2, 0) and 3/4 of (2, 1)
        view.render(1, 0, nullptr, 0, img);
        CHECK_NEAR(img[(2 * 5 + 0) * 3], 0.25, 1e-6);
        CHECK_NEAR(img[(2 * 5 + 1) * 3], 0.75, 1e-6);
        CHECK_NEAR(img[(1 * 5 + 2) * 3], 1.0, 1e-6);   // walls (0, 1) and (0, 2): 3/4 + 1/4
        CHECK_NEAR(img[(2 * 5 + 2) * 3], 0.0, 1e-6);
    }
    // top-down view at random positions against the brute-force overlap areas
    check_view_against_reference(build_maze_layout(named_maze_grid("U"), 4.0), 1);
    check_view_against_reference(build_maze_layout(named_maze_grid("Fall"), 8.0), 2);
    check_view_against_reference(build_maze_layout(named_maze_grid("Push"), 8.0), 3);
    check_view_against_reference(build_maze_layout(named_maze_grid("FourRooms"), 2.0), 4);
    std::printf("test_env_maze: ok\n");
    return 0;
}
