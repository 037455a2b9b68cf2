#include "env/task_config.h"

#include "core/parse.h"

#include <cstdio>

namespace {

bool fail(std::string* error, const std::string& message) {
    if (error) *error = message;
    return false;
}

}  // namespace

const std::vector<std::string>& task_names() {
    static const std::vector<std::string> names = {"PointMaze", "AntMaze",    "AntMazeW", "AntPush",
                                                   "AntFall",   "AntFourRooms", "Reacher3D", "Pusher"};
    return names;
}

bool is_task_flag(const std::string& key, bool* takes_value) {
    const std::string k = strip_option_dashes(key);
    const bool valued = k == "env" || k == "reward" || k == "stochastic" || k == "manual-collision" ||
                        k == "episode-length" || k == "early-stop" || k == "xml";
    if (takes_value) *takes_value = valued;
    return valued || k == "image";
}

bool parse_task_flag(TaskConfig& config, const std::string& key, const std::string& value, std::string* error) {
    const std::string k = strip_option_dashes(key);
    if (k == "env") {
        for (const std::string& n : task_names()) {
            if (n == value) {
                config.name = value;
                return true;
            }
        }
        std::string known;
        for (const std::string& n : task_names()) known += (known.empty() ? "" : ", ") + n;
        return fail(error, "unknown task '" + value + "' (known: " + known + ")");
    }
    if (k == "reward") {
        if (value == "default") config.reward = RewardMode::task_default;
        else if (value == "dense") config.reward = RewardMode::dense;
        else if (value == "sparse") config.reward = RewardMode::sparse;
        else return fail(error, "--reward wants dense, sparse or default, got '" + value + "'");
        return true;
    }
    if (k == "stochastic") {
        double sigma = 0;
        if (!parse_double(value, &sigma) || sigma < 0 || sigma > 10)
            return fail(error, "--stochastic wants a standard deviation in [0, 10], got '" + value + "'");
        config.stochastic_sigma = sigma;
        return true;
    }
    if (k == "image") {
        bool on = true;
        if (!value.empty() && !parse_bool(value, &on)) return fail(error, "--image wants 0 or 1, got '" + value + "'");
        config.image = on;
        return true;
    }
    if (k == "manual-collision") {
        if (!parse_bool(value, &config.manual_collision))
            return fail(error, "--manual-collision wants 0 or 1, got '" + value + "'");
        return true;
    }
    if (k == "episode-length") {
        int64_t n = 0;
        if (!parse_int64(value, &n) || n < 0 || n > 10000000)
            return fail(error, "--episode-length wants an integer in [0, 10000000] (0: the task's), got '" +
                                   value + "'");
        config.episode_length = int(n);
        return true;
    }
    if (k == "early-stop") {
        bool on = false;
        if (value == "default") config.early_stop = Switch::task_default;
        else if (parse_bool(value, &on)) config.early_stop = on ? Switch::on : Switch::off;
        else return fail(error, "--early-stop wants 0, 1 or default, got '" + value + "'");
        return true;
    }
    if (k == "xml") {
        config.xml_path = value;   // empty: the built-in model
        return true;
    }
    return fail(error, "unknown task option '" + key + "'");
}

std::vector<std::pair<std::string, std::string>> task_config_entries(const TaskConfig& c) {
    char sigma[32];
    std::snprintf(sigma, sizeof sigma, "%.17g", c.stochastic_sigma);
    const char* reward = c.reward == RewardMode::dense    ? "dense"
                         : c.reward == RewardMode::sparse ? "sparse"
                                                          : "default";
    const char* early = c.early_stop == Switch::on ? "1" : c.early_stop == Switch::off ? "0" : "default";
    return {{"env", c.name},
            {"reward", reward},
            {"stochastic", sigma},
            {"image", c.image ? "1" : "0"},
            {"manual-collision", c.manual_collision ? "1" : "0"},
            {"episode-length", std::to_string(c.episode_length)},
            {"early-stop", early},
            {"xml", c.xml_path}};
}

const char* task_flags_help() {
    return "task options:\n"
           "  --env NAME              PointMaze AntMaze AntMazeW AntPush AntFall AntFourRooms Reacher3D Pusher\n"
           "  --reward dense|sparse   -distance, or -1 until within the success threshold (default: per task)\n"
           "  --stochastic SIGMA      add N(0, SIGMA^2) to x and y after every step (mazes; the paper's\n"
           "                          Stoch. tasks use 0.05; default 0: off)\n"
           "  --image                 append the 5x5x3 top-down view (mazes)\n"
           "  --manual-collision 0|1  revert x,y when a step ends inside a wall cell (mazes; default 1)\n"
           "  --episode-length N      steps per episode (default 0: the task's)\n"
           "  --early-stop 0|1        end at the next multiple of 10 steps after success (default: AntMazeW only)\n"
           "  --xml FILE              compile this MJCF (e.g. an edited --export-xml) instead of the built-in model\n";
}
