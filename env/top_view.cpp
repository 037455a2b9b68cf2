#include "env/top_view.h"

#include <algorithm>
#include <cmath>

namespace {

// overlap of a unit interval centred at frac (in [0, 1) of cell 0) with cells -1, 0, +1
void overlaps(double frac, double* w) {
    w[0] = std::max(0.0, 0.5 - frac);
    w[1] = std::min(1.0, frac + 0.5) - std::max(0.0, frac - 0.5);
    w[2] = std::max(0.0, frac - 0.5);
}

// adds one cell-sized object at offset (dx, dy) from the robot to channel ch
void splat(double dx, double dy, double scale, int ch, float* out) {
    const double row = 2 + (dy + scale / 2) / scale;
    const double col = 2 + (dx + scale / 2) / scale;
    const double r0 = std::floor(row), c0 = std::floor(col);
    if (!(r0 >= -1 && r0 <= top_view_size && c0 >= -1 && c0 <= top_view_size)) return;   // no overlap (or NaN)
    double wr[3], wc[3];
    overlaps(row - r0, wr);
    overlaps(col - c0, wc);
    for (int a = 0; a < 3; ++a) {
        const int r = int(r0) + a - 1;
        if (r < 0 || r >= top_view_size || wr[a] == 0) continue;
        for (int b = 0; b < 3; ++b) {
            const int c = int(c0) + b - 1;
            if (c < 0 || c >= top_view_size) continue;
            out[(r * top_view_size + c) * top_view_channels + ch] += float(wr[a] * wc[b]);
        }
    }
}

}  // namespace

TopView::TopView(const MazeLayout& maze) : scale_(maze.scale) {
    for (int i = 0; i < maze.grid.rows; ++i) {
        for (int j = 0; j < maze.grid.cols; ++j) {
            const CellKind k = maze.grid.at(i, j).kind;
            std::vector<double>* list = k == CellKind::wall ? &walls_ : k == CellKind::chasm ? &chasms_ : nullptr;
            if (!list) continue;
            list->push_back(maze.cell_x(j));
            list->push_back(maze.cell_y(i));
        }
    }
}

void TopView::render(double x, double y, const double* block_xy, int num_blocks, float* out) const {
    std::fill(out, out + top_view_dim, 0.0f);
    for (size_t k = 0; k < walls_.size(); k += 2) splat(walls_[k] - x, walls_[k + 1] - y, scale_, 0, out);
    for (size_t k = 0; k < chasms_.size(); k += 2) splat(chasms_[k] - x, chasms_[k + 1] - y, scale_, 1, out);
    for (int b = 0; b < num_blocks; ++b) splat(block_xy[2 * b] - x, block_xy[2 * b + 1] - y, scale_, 2, out);
}
