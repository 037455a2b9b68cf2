// The shortest free path across a task's top-down map (env/task_map.h), for an oracle high level
// that leads a controller around walls (bin/waypoints). The map's bounds are cut into square
// cells of side `resolution`; a cell is free when its centre keeps at least `clearance` from every
// wall, chasm and block rectangle; Dijkstra over the 8-connected free cells (steps 1 and sqrt 2)
// joins the cell nearest `from` to the cell nearest `to`. Example:
//
//   const TaskMap map = task->map();
//   const double from[2] = {0, 0}, to[2] = {map.goal[0], map.goal[1]};
//   std::vector<double> path = shortest_free_path(map, from, to, 1.0, 0.25);   // (n x 2), or empty
//   std::vector<double> carrot(2);
//   size_t at = 0;                                        // advances along the path, never back
//   point_ahead(path, ag, 4.0, &at, carrot.data());       // the path point 4 further on than ag's nearest
#pragma once
#include "env/task_map.h"

#include <cstddef>
#include <vector>

// (n x 2) world x, y of cell centres from near `from` to near `to`; empty when either end lies
// in no free cell's reach or no free path joins them. clearance >= 0, resolution > 0.
std::vector<double> shortest_free_path(const TaskMap& map, const double from[2], const double to[2], double clearance,
                                       double resolution);

// a clearance that leaves the narrowest corridor half free: a quarter of the smallest wall
// rectangle side (cells are squares of the maze's cell size), 0.5 without walls
double default_clearance(const TaskMap& map);

// On path (n x 2, n >= 1): moves *index forward to the path point nearest p among those at or
// after it within 2 x ahead of path length, then writes to out (2) the point `ahead` further along the path (its last point
// when the path ends first).
void point_ahead(const std::vector<double>& path, const double p[2], double ahead, size_t* index, double* out);
