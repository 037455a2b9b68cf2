// The 7-DoF arm of Reacher3D and Pusher (the PETS arm; spec envs.md "Agents", envs-sources.md
// 3.7): MJCF of both tasks and the analytic end-effector position used as Reacher3D's achieved
// goal. Arm qpos = [shoulder pan, shoulder lift, upper-arm roll, elbow flex, forearm roll,
// wrist flex, wrist roll], then the task's own dofs (Reacher3D: target x, y, z; Pusher: object
// y, x, goal y, x). Example:
//
//   double ee[3];
//   reacher_end_effector(d->qpos, ee);    // the "fingertip" site's world position
#pragma once
#include <string>

constexpr int arm_joint_dim = 7;
constexpr double reacher_ctrl_limit = 20;
constexpr int reacher_frame_skip = 2;       // RK4, 0.01 s
constexpr double pusher_ctrl_limit = 2;
constexpr int pusher_frame_skip = 4;        // Euler, 0.01 s

// Reacher3D: no contacts, gravity 0; body "target" with slides target_x/y/z whose qpos is the
// target's world position; site "fingertip" at the end effector.
std::string reacher_mjcf();
// Pusher: gravity 0, frictionless contacts between the pusher capsules, the object cylinder and
// the table; bodies "tips_arm" (the wrist), "object" and "goal".
std::string pusher_mjcf();

// Reacher3D end effector from the arm angles: the shoulder-lift origin plus the upper arm
// (0.4), the forearm (0.321) and the hand (0.16828) along the joint axes.
// qpos: the 7 arm angles (only the first 6 matter); out (3).
void reacher_end_effector(const double* qpos, double* out);

// bounding box of every point the Reacher3D end effector (or the Pusher wrist) can reach
void reacher_reach_box(double* lo, double* hi);   // lo, hi (3)
void pusher_reach_box(double* lo, double* hi);    // lo, hi (3)
