// Maze grids and the geometry they become: cell centres, wall and platform boxes, movable blocks,
// and the MJCF worldbody elements for them (spec: envs.md "Maze builder").
//
// Grid row i maps to y and column j to x. With S the cell size and (i_r, j_r) the first start
// cell 'r' in row-major order, cell (i, j) has centre (j*S - j_r*S, i*S - i_r*S), so the robot
// starts at the world origin. Example:
//
//   MazeLayout maze = build_maze_layout(named_maze_grid("U"), 4.0);
//   maze.cell_x(3), maze.cell_y(3);          // (8, 8)
//   maze.in_wall(0.0, 4.0);                  // true: the inner wall of the U
//   std::string world = maze_worldbody_mjcf(maze);
#pragma once
#include <cstdint>
#include <string>
#include <vector>

enum class CellKind : uint8_t { free, wall, start, goal, chasm, block };

// allowed slide axes of a movable block (bit set)
enum BlockAxis : uint8_t { block_axis_x = 1, block_axis_y = 2, block_axis_z = 4 };

struct MazeCell {
    CellKind kind = CellKind::free;
    uint8_t block_axes = 0;   // BlockAxis bits, only for CellKind::block
};

struct MazeGrid {
    int rows = 0;
    int cols = 0;
    std::vector<MazeCell> cells;   // (rows x cols), row-major
    const MazeCell& at(int i, int j) const { return cells[size_t(i) * cols + j]; }
};

// Parses rows of space-separated codes: 1 wall, 0 free, r start, g goal (free floor), -1 chasm,
// X Y Z XY XZ YZ movable block with those slide axes. All rows must have the same length and
// at least one cell must be 'r'.
bool parse_maze_grid(const std::vector<std::string>& rows, MazeGrid* grid, std::string* error);

// The grids of envs.md: "U", "Push", "Fall", "W", "FourRooms". Throws std::runtime_error on an
// unknown name.
MazeGrid named_maze_grid(const std::string& name);

struct MazeBox {
    double center[3];
    double half[3];   // half extents
};

struct MazeBlock {
    int row, col;
    uint8_t axes;       // BlockAxis bits
    bool can_fall;      // allowed to slide in z
    double mass;
    MazeBox box;        // at rest
    std::string name;   // body name; its joints are name + "_x", "_y", "_z"
};

struct MazeLayout {
    MazeGrid grid;
    double scale = 1.0;          // S, the cell size
    int start_row = 0;           // the first 'r': the world origin
    int start_col = 0;
    bool elevated = false;       // any chasm: every non-chasm cell stands on a platform
    double height_offset = 0.0;  // S/2 when elevated, else 0
    std::vector<MazeBox> walls;
    std::vector<MazeBox> platforms;
    std::vector<MazeBlock> blocks;
    double x_min = 0, x_max = 0, y_min = 0, y_max = 0;   // the rectangle covering the grid

    double cell_x(int j) const { return (j - start_col) * scale; }
    double cell_y(int i) const { return (i - start_row) * scale; }
    // x, y inside a wall cell's box, bounds included
    bool in_wall(double x, double y) const;
};

// Throws std::runtime_error when scale is not positive.
MazeLayout build_maze_layout(const MazeGrid& grid, double scale);

// The floor plane (half size max(40, grid extent + S)), a light, walls, platforms and block
// bodies as MJCF elements for the worldbody.
std::string maze_worldbody_mjcf(const MazeLayout& maze);

// The default geom solimp of a model holding this maze: ".995 .995 .01" when it has movable
// blocks, else ".8 .8 .01".
const char* maze_default_solimp(const MazeLayout& maze);
