#include "env/map_path.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <utility>

namespace {

// distance from (x, y) to the rectangle r (0 inside)
double rect_distance(const MapRect& r, double x, double y) {
    const double dx = std::max({r.x0 - x, 0.0, x - r.x1}), dy = std::max({r.y0 - y, 0.0, y - r.y1});
    return std::hypot(dx, dy);
}

struct CellGrid {
    double x0 = 0, y0 = 0, h = 1;
    int nx = 0, ny = 0;
    std::vector<char> free;   // (ny x nx)

    double cx(int i) const { return x0 + (i + 0.5) * h; }
    double cy(int j) const { return y0 + (j + 0.5) * h; }
};

CellGrid free_cells(const TaskMap& map, double clearance, double resolution) {
    CellGrid g;
    g.x0 = map.bounds.x0;
    g.y0 = map.bounds.y0;
    g.h = resolution;
    g.nx = std::max(1, int(std::ceil((map.bounds.x1 - map.bounds.x0) / resolution)));
    g.ny = std::max(1, int(std::ceil((map.bounds.y1 - map.bounds.y0) / resolution)));
    g.free.assign(size_t(g.nx) * size_t(g.ny), 1);
    for (const std::vector<MapRect>* rects : {&map.walls, &map.chasms, &map.blocks})
        for (const MapRect& r : *rects)
            for (int j = 0; j < g.ny; ++j)
                for (int i = 0; i < g.nx; ++i)
                    if (rect_distance(r, g.cx(i), g.cy(j)) < clearance) g.free[size_t(j) * g.nx + i] = 0;
    return g;
}

// the free cell whose centre is nearest p, -1 if none lies within 2 cells of it
long nearest_free(const CellGrid& g, const double p[2]) {
    long best = -1;
    double best_d = 2 * g.h * std::sqrt(2.0);
    for (int j = 0; j < g.ny; ++j)
        for (int i = 0; i < g.nx; ++i) {
            const double d = std::hypot(g.cx(i) - p[0], g.cy(j) - p[1]);
            if (g.free[size_t(j) * g.nx + i] && d <= best_d) best_d = d, best = long(j) * g.nx + i;
        }
    return best;
}

}  // namespace

std::vector<double> shortest_free_path(const TaskMap& map, const double from[2], const double to[2], double clearance,
                                       double resolution) {
    const CellGrid g = free_cells(map, clearance, resolution);
    const long start = nearest_free(g, from), end = nearest_free(g, to);
    if (start < 0 || end < 0) return {};
    const size_t n = g.free.size();
    std::vector<double> dist(n, std::numeric_limits<double>::infinity());
    std::vector<long> prev(n, -1);
    using Item = std::pair<double, long>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
    dist[size_t(start)] = 0;
    open.push({0.0, start});
    while (!open.empty()) {
        const auto [d, c] = open.top();
        open.pop();
        if (d > dist[size_t(c)]) continue;
        if (c == end) break;
        const int i = int(c % g.nx), j = int(c / g.nx);
        for (int dj = -1; dj <= 1; ++dj)
            for (int di = -1; di <= 1; ++di) {
                const int a = i + di, b = j + dj;
                if ((di == 0 && dj == 0) || a < 0 || b < 0 || a >= g.nx || b >= g.ny) continue;
                const long k = long(b) * g.nx + a;
                // a diagonal step also needs both side cells free, so it never cuts a wall corner
                if (!g.free[size_t(k)] || !g.free[size_t(j) * g.nx + a] || !g.free[size_t(b) * g.nx + i]) continue;
                const double nd = d + ((di != 0 && dj != 0) ? std::sqrt(2.0) : 1.0) * g.h;
                if (nd < dist[size_t(k)]) dist[size_t(k)] = nd, prev[size_t(k)] = c, open.push({nd, k});
            }
    }
    if (!std::isfinite(dist[size_t(end)])) return {};
    std::vector<double> path;
    for (long c = end; c >= 0; c = prev[size_t(c)]) {
        path.push_back(g.cy(int(c / g.nx)));
        path.push_back(g.cx(int(c % g.nx)));
    }
    std::reverse(path.begin(), path.end());   // (y, x) pairs pushed backwards read as (x, y) forwards
    return path;
}

double default_clearance(const TaskMap& map) {
    double side = std::numeric_limits<double>::infinity();
    for (const MapRect& r : map.walls) side = std::min({side, r.x1 - r.x0, r.y1 - r.y0});
    return std::isfinite(side) ? side / 4 : 0.5;
}

void point_ahead(const std::vector<double>& path, const double p[2], double ahead, size_t* index, double* out) {
    const size_t n = path.size() / 2;
    size_t at = std::min(*index, n - 1);
    const size_t first = at;
    // the nearest point within 2 x ahead of path length after the last one: a path that passes
    // near itself (the two arms of a U) never makes the carrot jump across a wall
    double best = std::hypot(path[2 * at] - p[0], path[2 * at + 1] - p[1]), along = 0;
    for (size_t k = first + 1; k < n && along <= 2 * ahead; ++k) {
        along += std::hypot(path[2 * k] - path[2 * k - 2], path[2 * k + 1] - path[2 * k - 1]);
        const double d = std::hypot(path[2 * k] - p[0], path[2 * k + 1] - p[1]);
        if (d < best) best = d, at = k;
    }
    *index = at;
    double left = ahead;
    size_t k = at;
    while (k + 1 < n) {
        const double step = std::hypot(path[2 * k + 2] - path[2 * k], path[2 * k + 3] - path[2 * k + 1]);
        if (step >= left) {
            const double f = left / step;
            out[0] = path[2 * k] + f * (path[2 * k + 2] - path[2 * k]);
            out[1] = path[2 * k + 1] + f * (path[2 * k + 3] - path[2 * k + 1]);
            return;
        }
        left -= step;
        ++k;
    }
    out[0] = path[2 * (n - 1)];
    out[1] = path[2 * (n - 1) + 1];
}
