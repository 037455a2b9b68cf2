// The Ant of the HIRO-family mazes (spec envs.md "Agents", envs-sources.md 2.1): its MJCF, placed
// in a maze, and its constants. qpos = [x, y, z, qw, qx, qy, qz, hip_1, ankle_1, ..., hip_4,
// ankle_4] (15), then any block dofs; the 8 motors act in the order hip_4, ankle_4, hip_1,
// ankle_1, hip_2, ankle_2, hip_3, ankle_3. Example:
//
//   Physics p = Physics::from_text(ant_mjcf(build_maze_layout(named_maze_grid("U"), 4)), "AntMaze");
#pragma once
#include "env/maze.h"

#include <string>

constexpr int ant_qpos_dim = 15;       // torso free joint (7) + 8 hinges
constexpr int ant_qvel_dim = 14;
constexpr int ant_action_dim = 8;
constexpr double ant_ctrl_limit = 30;  // every motor: ctrl in [-30, 30], gear 1
constexpr int ant_frame_skip = 5;      // physics steps (0.02 s, RK4) per action
constexpr double ant_torso_height = 0.75;   // above the maze floor (lifted by S/2 when elevated)

// A whole model: the Ant at the origin plus the maze's floor, walls, platforms and blocks.
std::string ant_mjcf(const MazeLayout& maze);
