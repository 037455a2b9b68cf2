// The maze tasks (spec envs.md "Tasks"): PointMaze, AntMaze (U), AntMazeW, AntPush, AntFall,
// AntFourRooms. An Ant or a Point in a maze grid, the goal given as x,y (x,y,z for AntFall), with
// manual collision, the --stochastic x,y noise and the --image top-down view.
//
// Observation: the agent's qpos then qvel (Ant 15 + 14, Point 3 + 3), the 75 view values with
// --image, and 0.001 * the step index. Built through make_task (env/task.h).
#pragma once
#include "env/task.h"

#include <memory>

// the maze task of config.name, or null when config.name is not a maze task; throws
// std::runtime_error on a bad option or model
std::unique_ptr<Task> make_maze_task(const TaskConfig& config);
