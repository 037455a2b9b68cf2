// A top-down SVG picture of a task: walls (grey), chasms (black), movable blocks (red), start
// positions (green), the evaluation goal with its success radius (blue), and optional
// trajectories drawn as polylines. World x grows to the right and y upwards. Example:
//
//   std::vector<std::vector<double>> paths = {{0, 0, 0.5, 0.1, 1.0, 0.4}};   // one path (3 x 2)
//   write_text_file("map.svg", svg_map(task->map(), paths));
#pragma once
#include "env/task_map.h"

#include <string>
#include <vector>

// trajectories: each (T x 2) world x, y, row-major
std::string svg_map(const TaskMap& map, const std::vector<std::vector<double>>& trajectories);
