#include "env/maze.h"

#include "env/text_format.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace {

bool parse_cell(const std::string& code, MazeCell* cell) {
    struct Code {
        const char* text;
        CellKind kind;
        uint8_t axes;
    };
    static const Code codes[] = {
        {"0", CellKind::free, 0},
        {"1", CellKind::wall, 0},
        {"r", CellKind::start, 0},
        {"g", CellKind::goal, 0},
        {"-1", CellKind::chasm, 0},
        {"X", CellKind::block, block_axis_x},
        {"Y", CellKind::block, block_axis_y},
        {"Z", CellKind::block, block_axis_z},
        {"XY", CellKind::block, block_axis_x | block_axis_y},
        {"XZ", CellKind::block, block_axis_x | block_axis_z},
        {"YZ", CellKind::block, block_axis_y | block_axis_z},
    };
    for (const Code& c : codes) {
        if (code == c.text) {
            cell->kind = c.kind;
            cell->block_axes = c.axes;
            return true;
        }
    }
    return false;
}

MazeBox make_box(double x, double y, double z, double hx, double hy, double hz) {
    return MazeBox{{x, y, z}, {hx, hy, hz}};
}

}  // namespace

bool parse_maze_grid(const std::vector<std::string>& rows, MazeGrid* grid, std::string* error) {
    MazeGrid g;
    bool has_start = false;
    for (size_t i = 0; i < rows.size(); ++i) {
        std::istringstream in(rows[i]);
        std::string code;
        int cols = 0;
        while (in >> code) {
            MazeCell cell;
            if (!parse_cell(code, &cell)) {
                if (error) *error = "maze row " + std::to_string(i) + ": unknown cell code '" + code + "'";
                return false;
            }
            has_start |= cell.kind == CellKind::start;
            g.cells.push_back(cell);
            ++cols;
        }
        if (i == 0) g.cols = cols;
        if (cols == 0 || cols != g.cols) {
            if (error) *error = "maze row " + std::to_string(i) + " has " + std::to_string(cols) +
                                " cells, expected " + std::to_string(g.cols);
            return false;
        }
        ++g.rows;
    }
    if (!has_start) {
        if (error) *error = "maze has no start cell 'r'";
        return false;
    }
    *grid = g;
    return true;
}

MazeGrid named_maze_grid(const std::string& name) {
    static const struct {
        const char* name;
        std::vector<std::string> rows;
    } grids[] = {
        {"U", {"1 1 1 1 1", "1 r 0 0 1", "1 1 1 0 1", "1 0 0 0 1", "1 1 1 1 1"}},
        {"Push", {"1 1 1 1 1", "1 0 r 1 1", "1 0 XY 0 1", "1 1 0 1 1", "1 1 1 1 1"}},
        {"Fall", {"1 1 1 1", "1 r 0 1", "1 0 YZ 1", "1 -1 -1 1", "1 0 0 1", "1 1 1 1"}},
        {"W",
         {"1 1 1 1 1 1 1 1 1 1", "1 r r r r r r r r 1", "1 r r r r r r r r 1", "1 1 1 1 1 1 1 r r 1",
          "1 0 r r r r r r r 1", "1 0 r r r r r r r 1", "1 1 1 1 1 1 1 r r 1", "1 r r r r r r r r 1",
          "1 r r r r r r r r 1", "1 1 1 1 1 1 1 1 1 1"}},
        {"FourRooms",
         {"1 1 1 1 1 1 1 1 1 1 1", "1 0 0 0 0 1 0 0 0 0 1", "1 0 r 0 0 1 0 0 0 0 1",
          "1 0 0 0 0 0 0 0 0 0 1", "1 0 0 0 0 1 0 0 0 0 1", "1 1 0 1 1 1 1 1 0 1 1",
          "1 0 0 0 0 1 0 0 0 0 1", "1 0 0 0 0 1 0 0 0 0 1", "1 0 0 0 0 0 0 0 0 0 1",
          "1 0 0 0 0 1 0 0 0 g 1", "1 1 1 1 1 1 1 1 1 1 1"}},
    };
    for (const auto& g : grids) {
        if (name == g.name) {
            MazeGrid grid;
            std::string error;
            if (!parse_maze_grid(g.rows, &grid, &error)) throw std::runtime_error(error);
            return grid;
        }
    }
    throw std::runtime_error("unknown maze grid '" + name + "' (known: U, Push, Fall, W, FourRooms)");
}

bool MazeLayout::in_wall(double x, double y) const {
    for (const MazeBox& w : walls) {
        if (std::fabs(x - w.center[0]) <= w.half[0] && std::fabs(y - w.center[1]) <= w.half[1]) return true;
    }
    return false;
}

MazeLayout build_maze_layout(const MazeGrid& grid, double scale) {
    if (!(scale > 0)) throw std::runtime_error("maze cell size must be positive");
    MazeLayout m;
    m.grid = grid;
    m.scale = scale;
    const double S = scale;

    // origin: the first start cell in row-major order
    bool found = false;
    for (int i = 0; i < grid.rows && !found; ++i) {
        for (int j = 0; j < grid.cols && !found; ++j) {
            if (grid.at(i, j).kind == CellKind::start) {
                m.start_row = i;
                m.start_col = j;
                found = true;
            }
        }
    }
    if (!found) throw std::runtime_error("maze has no start cell 'r'");
    for (const MazeCell& c : grid.cells) m.elevated |= c.kind == CellKind::chasm;
    m.height_offset = m.elevated ? S / 2 : 0.0;

    // boxes per cell
    for (int i = 0; i < grid.rows; ++i) {
        for (int j = 0; j < grid.cols; ++j) {
            const MazeCell& c = grid.at(i, j);
            const double x = m.cell_x(j), y = m.cell_y(i);
            if (m.elevated && c.kind != CellKind::chasm)
                m.platforms.push_back(make_box(x, y, S / 4, S / 2, S / 2, S / 4));
            if (c.kind == CellKind::wall)
                m.walls.push_back(make_box(x, y, m.height_offset + S / 4, S / 2, S / 2, S / 4));
            if (c.kind == CellKind::block) {
                MazeBlock b;
                b.row = i;
                b.col = j;
                b.axes = c.block_axes;
                b.can_fall = (c.block_axes & block_axis_z) != 0;
                b.mass = b.can_fall ? 0.001 : 0.0002;
                const double shrink = b.can_fall ? 0.99 : 1.0;
                b.box = make_box(x, y, m.height_offset + S / 4, S / 2 * shrink, S / 2 * shrink, S / 4);
                b.name = "block_" + std::to_string(i) + "_" + std::to_string(j);
                m.blocks.push_back(b);
            }
        }
    }
    m.x_min = m.cell_x(0) - S / 2;
    m.x_max = m.cell_x(grid.cols - 1) + S / 2;
    m.y_min = m.cell_y(0) - S / 2;
    m.y_max = m.cell_y(grid.rows - 1) + S / 2;
    return m;
}

const char* maze_default_solimp(const MazeLayout& maze) {
    return maze.blocks.empty() ? ".8 .8 .01" : ".995 .995 .01";
}

std::string maze_worldbody_mjcf(const MazeLayout& m) {
    std::string xml;
    const double S = m.scale;

    // light and floor
    const double extent = std::max({std::fabs(m.x_min), std::fabs(m.x_max), std::fabs(m.y_min), std::fabs(m.y_max)});
    const double floor_half = std::max(40.0, extent + S);
    append_format(xml, "    <light name=\"sun\" directional=\"true\" pos=\"0 0 %s\" dir=\"0 0 -1\"/>\n",
                  num(4 * extent).c_str());
    append_format(xml,
                  "    <geom name=\"floor\" type=\"plane\" pos=\"0 0 0\" size=\"%s\" contype=\"1\" "
                  "conaffinity=\"1\" condim=\"3\" rgba=\"0.8 0.9 0.8 1\"/>\n",
                  vec3(floor_half, floor_half, 40).c_str());

    // static boxes
    auto box_geom = [&](const char* prefix, int i, int j, const MazeBox& b, const char* rgba) {
        append_format(xml,
                      "    <geom name=\"%s_%d_%d\" type=\"box\" pos=\"%s\" size=\"%s\" contype=\"1\" "
                      "conaffinity=\"1\" rgba=\"%s\"/>\n",
                      prefix, i, j, vec3(b.center[0], b.center[1], b.center[2]).c_str(),
                      vec3(b.half[0], b.half[1], b.half[2]).c_str(), rgba);
    };
    size_t wall = 0, platform = 0;
    for (int i = 0; i < m.grid.rows; ++i) {
        for (int j = 0; j < m.grid.cols; ++j) {
            const CellKind k = m.grid.at(i, j).kind;
            if (m.elevated && k != CellKind::chasm)
                box_geom("elevated", i, j, m.platforms[platform++], "0.9 0.9 0.9 1");
            if (k == CellKind::wall) box_geom("wall", i, j, m.walls[wall++], "0.4 0.4 0.4 1");
        }
    }

    // movable blocks: a body with one box and a slide joint per allowed axis
    for (const MazeBlock& b : m.blocks) {
        append_format(xml, "    <body name=\"%s\" pos=\"%s\">\n", b.name.c_str(),
                      vec3(b.box.center[0], b.box.center[1], b.box.center[2]).c_str());
        append_format(xml,
                      "      <geom name=\"%s_geom\" type=\"box\" size=\"%s\" mass=\"%s\" contype=\"1\" "
                      "conaffinity=\"1\" rgba=\"0.9 0.1 0.1 1\"/>\n",
                      b.name.c_str(), vec3(b.box.half[0], b.box.half[1], b.box.half[2]).c_str(), num(b.mass).c_str());
        const struct {
            uint8_t bit;
            const char* suffix;
            const char* axis;
        } axes[] = {{block_axis_x, "x", "1 0 0"}, {block_axis_y, "y", "0 1 0"}, {block_axis_z, "z", "0 0 1"}};
        for (const auto& a : axes) {
            if (!(b.axes & a.bit)) continue;
            std::string limits = "limited=\"false\"";
            if (a.bit == block_axis_z)
                limits = "limited=\"true\" range=\"" + num(-m.height_offset) + " 0\"";
            else if (b.can_fall)
                limits = "limited=\"true\" range=\"" + num(-S) + " " + num(S) + "\"";
            append_format(xml,
                          "      <joint name=\"%s_%s\" type=\"slide\" axis=\"%s\" pos=\"0 0 0\" armature=\"0\" "
                          "damping=\"0\" margin=\"0.01\" %s/>\n",
                          b.name.c_str(), a.suffix, a.axis, limits.c_str());
        }
        xml += "    </body>\n";
    }
    return xml;
}
