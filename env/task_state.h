// Everything a task needs to continue an episode bit for bit: the physics state, the step
// counter, the goal, and the task's random stream. Saved with Task::save_state, restored with
// Task::restore_state, and turned into bytes for checkpoints (core/tensor_file.h add_bytes).
//
//   TaskState s;
//   task->save_state(&s);                       // reuses s's buffers: no allocation after the first
//   std::vector<uint8_t> bytes = task_state_to_bytes(s);
//   if (!task_state_from_bytes(bytes.data(), bytes.size(), &s, &error)) ...
//   task->restore_state(s);
#pragma once
#include "core/rng.h"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

struct TaskState {
    std::vector<double> qpos;             // (nq)
    std::vector<double> qvel;             // (nv)
    std::vector<double> act;              // (na)
    std::vector<double> qacc_warmstart;   // (nv) the constraint solver's warm start
    double time = 0.0;
    int64_t step = 0;                     // steps taken in the episode
    bool reached = false;                 // the goal was reached earlier in the episode
    std::vector<float> desired_goal;      // (goal_dim)
    RngState rng{};
};

// a self-describing byte string (native little-endian layout)
std::vector<uint8_t> task_state_to_bytes(const TaskState& state);
// parses task_state_to_bytes output; false with *error set when the bytes are malformed
bool task_state_from_bytes(const uint8_t* data, size_t size, TaskState* state, std::string* error);
