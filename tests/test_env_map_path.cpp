// The oracle's path planner (env/map_path.h): on the U maze the shortest free path goes round the
// inner wall, keeps its clearance from every wall (checked against the wall rectangles directly),
// moves one cell at a time and is about as long as the shortest Euclidean route round the
// inflated corner; a wall across the corridor leaves no path; the carrot point runs along the
// path, stops at its end, and never jumps to a later arm that passes nearby.
#include "env/map_path.h"
#include "env/task.h"
#include "tests/check.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

namespace {

double gap(const MapRect& r, double x, double y) {
    const double dx = std::max({r.x0 - x, 0.0, x - r.x1}), dy = std::max({r.y0 - y, 0.0, y - r.y1});
    return std::sqrt(dx * dx + dy * dy);
}

double path_length(const std::vector<double>& p) {
    double s = 0;
    for (size_t k = 2; k < p.size(); k += 2) s += std::hypot(p[k] - p[k - 2], p[k + 1] - p[k - 1]);
    return s;
}

void check_u_maze(const char* name) {
    TaskConfig config;
    config.name = name;
    std::unique_ptr<Task> task = make_task(config);
    const TaskMap map = task->map();
    const double clearance = default_clearance(map);
    CHECK(clearance == 1.0);   // walls are 4 x 4 cells
    const double from[2] = {0, 0}, to[2] = {map.goal[0], map.goal[1]};
    CHECK(to[0] == 0 && to[1] == 8);
    const std::vector<double> path = shortest_free_path(map, from, to, clearance, 0.25);
    CHECK(path.size() >= 4 && path.size() % 2 == 0);
    const size_t n = path.size() / 2;
    CHECK(std::hypot(path[0] - from[0], path[1] - from[1]) <= 0.25);
    CHECK(std::hypot(path[2 * n - 2] - to[0], path[2 * n - 1] - to[1]) <= 0.25);
    bool round_the_wall = false;
    for (size_t k = 0; k < n; ++k) {
        const double x = path[2 * k], y = path[2 * k + 1];
        for (const MapRect& w : map.walls) CHECK(gap(w, x, y) >= clearance);
        if (k > 0) CHECK(std::hypot(x - path[2 * k - 2], y - path[2 * k - 1]) <= 0.25 * std::sqrt(2.0) + 1e-9);
        round_the_wall |= y > 3 && y < 5 && x > 6.5;   // the free cell beside the inner wall (x 6..10)
    }
    CHECK(round_the_wall);
    // round the inflated inner corners (7, 1) and (7, 7): 2 sqrt(50) + 6 = 20.14; an 8-connected
    // grid path is at most 8% longer than the straight segments it follows
    const double length = path_length(path);
    CHECK(length >= 20.0 && length <= 20.14 * 1.083);
    std::printf("%s: free path of %zu cells, length %.2f, round the inner wall\n", name, n, length);
}

void check_blocked() {
    TaskMap map;
    map.bounds = {-5, -5, 5, 5};
    map.walls.push_back({-5, -0.5, 5, 0.5});   // across the whole map
    const double from[2] = {0, -3}, to[2] = {0, 3};
    CHECK(shortest_free_path(map, from, to, 0.3, 0.25).empty());
    map.walls[0].x1 = 3;                       // a gap from x = 3 to 5
    const std::vector<double> path = shortest_free_path(map, from, to, 0.3, 0.25);
    CHECK(!path.empty());
    for (size_t k = 0; k < path.size(); k += 2)
        if (path[k + 1] > -0.8 && path[k + 1] < 0.8) CHECK(path[k] >= 3.3);
    // an end inside a wall has no free cell near it
    const double inside[2] = {-2, 0};
    CHECK(shortest_free_path(map, from, inside, 0.3, 0.25).empty());
}

void check_point_ahead() {
    // a U: along x from (0,0) to (10,0), up to (10,2), back to (0,2)
    std::vector<double> path;
    for (int k = 0; k <= 10; ++k) path.insert(path.end(), {double(k), 0.0});
    for (int k = 1; k <= 2; ++k) path.insert(path.end(), {10.0, double(k)});
    for (int k = 9; k >= 0; --k) path.insert(path.end(), {double(k), 2.0});
    size_t at = 0;
    double out[2];
    const double p1[2] = {2.2, 0.4};
    point_ahead(path, p1, 3.0, &at, out);
    CHECK(at == 2 && out[0] == 5.0 && out[1] == 0.0);
    // near the upper arm, but the window after index 2 ends before it
    const double p2[2] = {2.1, 1.7};
    point_ahead(path, p2, 1.5, &at, out);
    CHECK(at == 2 && out[1] == 0.0);
    // never backwards
    const double p3[2] = {0.0, 0.0};
    point_ahead(path, p3, 1.5, &at, out);
    CHECK(at >= 2);
    // round the corner: index 9 + 2.5 along reaches (10, 1.5)
    at = 9;
    const double p4[2] = {9.0, 0.1};
    point_ahead(path, p4, 2.5, &at, out);
    CHECK(at == 9 && out[0] == 10.0 && std::fabs(out[1] - 1.5) < 1e-12);
    // past the end: the last point
    at = 20;
    const double p5[2] = {1.0, 2.0};
    point_ahead(path, p5, 4.0, &at, out);
    CHECK(at == 21 && out[0] == 0.0 && out[1] == 2.0);
}

}  // namespace

int main() {
    check_u_maze("AntMaze");
    check_u_maze("PointMaze");
    check_blocked();
    check_point_ahead();
    std::printf("map path: blocked maps have no path, the carrot follows the path\n");
    return 0;
}
