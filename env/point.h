// The Point of PointMaze (spec envs.md "Agents", envs-sources.md 2.3): its MJCF, placed in a
// maze, and its kinematic move. qpos = [x, y, theta] (slide x, slide y, hinge z), then any block
// dofs. An action (a0, a1) in [-1, 1] x [-0.25, 0.25] turns the heading by a1, moves 0.2 a0 along
// the new heading, then the caller runs one mj_step. Example:
//
//   point_move(m, d, action);   // action (2)
//   mj_step(m, d);
#pragma once
#include "env/maze.h"

#include <mujoco/mujoco.h>

#include <string>

constexpr int point_qpos_dim = 3;
constexpr int point_qvel_dim = 3;
constexpr int point_action_dim = 2;
constexpr double point_speed_limit = 1.0;    // |a0|
constexpr double point_turn_limit = 0.25;    // |a1|, radians per step
constexpr int point_frame_skip = 1;

// A whole model: the Point at the origin plus the maze's floor, walls, platforms and blocks.
std::string point_mjcf(const MazeLayout& maze);

// heading += a1, then x, y += 0.2 a0 (cos, sin)(heading), each clipped to [-100, 100];
// velocities untouched. action (2), already within the bounds.
void point_move(mjData* d, const double* action);
