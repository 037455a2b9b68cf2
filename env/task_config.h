// The options that choose and vary a task (spec envs.md "Tasks", "Variants"), parsed from
// command-line flags or "key value" lines so that programs can forward them. Example:
//
//   TaskConfig cfg;                       // AntMaze, the task's default reward, no variant
//   bool takes_value = false;
//   if (is_task_flag("--stochastic", &takes_value) &&
//       !parse_task_flag(cfg, "--stochastic", "0.05", &error)) { ... }
//
// Keys (leading dashes optional): env NAME, reward dense|sparse|default, stochastic SIGMA,
// image [0|1], manual-collision 0|1, episode-length N (0: the task's), early-stop 0|1|default,
// xml FILE (empty: the built-in model).
#pragma once
#include <string>
#include <utility>
#include <vector>

enum class RewardMode { task_default, dense, sparse };
enum class Switch { task_default, off, on };

struct TaskConfig {
    std::string name = "AntMaze";
    RewardMode reward = RewardMode::task_default;
    double stochastic_sigma = 0.0;   // N(0, sigma^2) added to x and y after every step; 0 is off
    bool image = false;              // append the 5x5x3 top-down view
    bool manual_collision = true;    // revert x,y when a step ends inside a wall cell (mazes)
    int episode_length = 0;          // steps per episode; 0 is the task's own
    Switch early_stop = Switch::task_default;   // end at the next multiple of 10 steps after success
    std::string xml_path;            // compile this MJCF file instead of the generated model
};

// every task name, in the order of spec envs.md
const std::vector<std::string>& task_names();

// true if key (with or without leading dashes) is a task option; *takes_value says whether it
// must be followed by a value ("image" alone means on)
bool is_task_flag(const std::string& key, bool* takes_value);

// sets one option; false with *error set on an unknown key or a bad value
bool parse_task_flag(TaskConfig& config, const std::string& key, const std::string& value, std::string* error);

// every option as (key, value), in the order above; parse_task_flag reads each back
std::vector<std::pair<std::string, std::string>> task_config_entries(const TaskConfig& config);

// a help paragraph listing the options, for programs' --help
const char* task_flags_help();
