// The 5x5x3 top-down view around the robot for the --image variants (spec envs.md "Variants",
// envs-sources.md 1.4). Channels: 0 walls, 1 chasms, 2 movable blocks. The view is centred on the
// robot's cell and translated only (not rotated): view row grows with y, column with x, the robot
// at the centre of cell (2, 2), one view cell per maze cell. Every object (a cell-sized square)
// adds to the view cells it overlaps the fraction of their area it covers. Example:
//
//   TopView view(maze);
//   view.render(x, y, block_xy, num_blocks, image);   // image (5 x 5 x 3)
#pragma once
#include "env/maze.h"

#include <vector>

constexpr int top_view_size = 5;
constexpr int top_view_channels = 3;
constexpr int top_view_dim = top_view_size * top_view_size * top_view_channels;   // 75

class TopView {
public:
    explicit TopView(const MazeLayout& maze);
    // robot at (x, y); block_xy (num_blocks x 2) the blocks' current centres; out (5 x 5 x 3),
    // index (row * 5 + col) * 3 + channel
    void render(double x, double y, const double* block_xy, int num_blocks, float* out) const;

private:
    double scale_;
    std::vector<double> walls_;    // (n x 2) wall cell centres
    std::vector<double> chasms_;   // (n x 2) chasm cell centres
};
