// What a top-down picture of a task shows (spec envs.md: walls, chasms, blocks, start, goal), in
// world x, y. Task::map() fills one; env/svg_map.h draws it with optional trajectories.
#pragma once
#include <vector>

struct MapRect {
    double x0, y0, x1, y1;   // x0 < x1, y0 < y1
};

struct TaskMap {
    MapRect bounds{0, 0, 1, 1};        // the area to draw
    std::vector<MapRect> walls;
    std::vector<MapRect> chasms;
    std::vector<MapRect> blocks;        // movable blocks (or the Pusher object) where they are now
    std::vector<double> starts;         // (n x 2) possible start positions
    double goal[2] = {0, 0};            // the evaluation goal
    double goal_radius = 0;             // the success threshold around it
    int trace_dims[2] = {0, 1};         // achieved-goal dims that trajectories plot as x, y
};
