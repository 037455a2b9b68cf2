// The 7-DoF arm tasks (spec envs.md "Tasks", envs-sources.md 3.7), absolute subgoals, c = 5:
//   Reacher3D  obs 17 (arm qpos 7, target 3, arm qvel 7); goal 3 = the end effector, desired =
//              the target drawn at reset (0, 0.25, 0) + N(0, 0.1^2) per axis.
//   Pusher     obs 20 (arm qpos 7, arm qvel 7, wrist 3, object 3); goal 6: achieved = (goal
//              marker, wrist), desired = (object at reset, object at reset); success and reward
//              from the object-to-marker distance.
// Built through make_task (env/task.h).
#pragma once
#include "env/task.h"

#include <memory>

// the arm task of config.name, or null when config.name is not an arm task; throws
// std::runtime_error on a bad option or model
std::unique_ptr<Task> make_arm_task(const TaskConfig& config);
