#include "rl/report_runs.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <dirent.h>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <sys/stat.h>

#include "core/parse.h"

namespace {

bool is_file(const std::string& path) {
    struct stat st;
    return stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

bool is_dir(const std::string& path) {
    struct stat st;
    return stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

std::string read_text(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error(path + ": cannot read");
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// the rows of a CSV file after its header, checked against the expected header columns
// (the file may have more columns after them); *columns receives the header
std::vector<std::vector<std::string>> read_csv(const std::string& path, const std::vector<std::string>& required,
                                               std::vector<std::string>* columns) {
    std::istringstream in(read_text(path));
    std::string line;
    if (!std::getline(in, line)) throw std::runtime_error(path + ": empty file");
    *columns = split_csv_line(line);
    for (const std::string& name : required)
        if (std::find(columns->begin(), columns->end(), name) == columns->end())
            throw std::runtime_error(path + ": no column '" + name + "' in the header");
    std::vector<std::vector<std::string>> rows;
    for (int number = 2; std::getline(in, line); ++number) {
        if (line.empty()) continue;
        std::vector<std::string> row = split_csv_line(line);
        // a last line cut short by a killed run is dropped, any other short line is an error
        if (row.size() != columns->size()) {
            if (in.peek() == EOF) break;
            throw std::runtime_error(path + ":" + std::to_string(number) + ": " + std::to_string(row.size()) +
                                     " fields, the header has " + std::to_string(columns->size()));
        }
        rows.push_back(std::move(row));
    }
    return rows;
}

size_t column_index(const std::vector<std::string>& columns, const std::string& name) {
    return size_t(std::find(columns.begin(), columns.end(), name) - columns.begin());
}

// the value of a field that may be empty (then *has is false)
double number_field(const std::string& path, const std::string& text, bool* has = nullptr) {
    if (has) {
        *has = !text.empty();
        if (text.empty()) return 0;
    }
    double v = 0;
    if (!parse_double(text, &v)) throw std::runtime_error(path + ": '" + text + "' is not a number");
    return v;
}

void read_evals(const std::string& folder, RunRecord* run) {
    const std::string path = folder + "/eval.csv";
    std::vector<std::string> cols;
    const auto rows = read_csv(path, {"step", "success_rate", "mean_return", "mean_final_distance", "reachability",
                                      "wall_seconds"}, &cols);
    const size_t i_step = column_index(cols, "step"), i_success = column_index(cols, "success_rate"),
                 i_return = column_index(cols, "mean_return"), i_dist = column_index(cols, "mean_final_distance"),
                 i_reach = column_index(cols, "reachability"), i_wall = column_index(cols, "wall_seconds");
    const size_t i_length = column_index(cols, "subgoal_length"), i_saturated = column_index(cols, "subgoal_saturated");
    const bool has_subgoal_columns = i_length < cols.size() && i_saturated < cols.size();
    for (const auto& row : rows) {
        EvalRow e;
        e.step = int64_t(number_field(path, row[i_step]));
        e.success_rate = number_field(path, row[i_success]);
        e.mean_return = number_field(path, row[i_return]);
        e.mean_final_distance = number_field(path, row[i_dist]);
        e.reachability = number_field(path, row[i_reach]);
        e.wall_seconds = number_field(path, row[i_wall]);
        if (has_subgoal_columns) {
            e.subgoal_length = number_field(path, row[i_length]);
            e.subgoal_saturated = number_field(path, row[i_saturated]);
        }
        run->evals.push_back(e);
    }
    std::stable_sort(run->evals.begin(), run->evals.end(),
                     [](const EvalRow& a, const EvalRow& b) { return a.step < b.step; });
}

void read_speed(const std::string& folder, RunRecord* run) {
    const std::string path = folder + "/train.csv";
    if (!is_file(path)) return;
    std::vector<std::string> cols;
    const auto rows = read_csv(path, {"steps_per_s"}, &cols);
    const size_t i = column_index(cols, "steps_per_s");
    double sum = 0;
    for (const auto& row : rows) sum += number_field(path, row[i]);
    if (!rows.empty()) run->steps_per_s = sum / double(rows.size());
}

void read_sweep_record(const std::string& folder, RunRecord* run) {
    const std::string path = folder + "/sweep.txt";
    if (!is_file(path)) return;
    std::istringstream in(read_text(path));
    std::string line;
    while (std::getline(in, line)) {
        const size_t eq = line.find(" = ");
        if (eq == std::string::npos) continue;
        if (line.substr(0, eq) == "peak_rss_kb") run->peak_rss_kb = int64_t(number_field(path, line.substr(eq + 3)));
    }
}

void read_timing(const std::string& folder, RunRecord* run) {
    const std::string path = folder + "/timing.csv";
    if (!is_file(path)) return;
    std::vector<std::string> cols;
    const auto rows = read_csv(path, {"step", "high_decisions", "high_decision_seconds"}, &cols);
    if (rows.empty()) return;
    const double decisions = number_field(path, rows.back()[column_index(cols, "high_decisions")]);
    const double seconds = number_field(path, rows.back()[column_index(cols, "high_decision_seconds")]);
    if (decisions > 0) run->decision_ms = 1e3 * seconds / decisions;
}

void read_trace(const std::string& folder, RunRecord* run) {
    const std::string path = folder + "/eval_trace.csv";
    if (!is_file(path)) return;
    std::vector<std::string> cols;
    const auto rows = read_csv(path, {"eval_step", "t", "achieved_x", "achieved_y", "subgoal_x", "subgoal_y"}, &cols);
    if (rows.empty()) return;
    const size_t i_eval = column_index(cols, "eval_step");
    const size_t i[4] = {column_index(cols, "achieved_x"), column_index(cols, "achieved_y"),
                         column_index(cols, "subgoal_x"), column_index(cols, "subgoal_y")};
    // only the latest evaluation in the file
    const double last = number_field(path, rows.back()[i_eval]);
    EvalTrace& tr = run->trace;
    tr.eval_step = int64_t(last);
    for (const auto& row : rows) {
        if (number_field(path, row[i_eval]) != last) continue;
        tr.achieved.push_back(number_field(path, row[i[0]]));
        tr.achieved.push_back(number_field(path, row[i[1]]));
        tr.subgoal.push_back(number_field(path, row[i[2]]));
        tr.subgoal.push_back(number_field(path, row[i[3]]));
    }
    run->has_trace = true;
}

void find_run_folders(const std::string& dir, int depth, std::vector<std::string>* out) {
    if (is_file(dir + "/config.txt") && is_file(dir + "/eval.csv")) out->push_back(dir);
    if (depth == 0) return;
    DIR* d = opendir(dir.c_str());
    if (!d) return;
    std::vector<std::string> children;
    while (const dirent* e = readdir(d)) {
        const std::string name = e->d_name;
        if (name == "." || name == "..") continue;
        if (is_dir(dir + "/" + name)) children.push_back(dir + "/" + name);
    }
    closedir(d);
    for (const std::string& c : children) find_run_folders(c, depth - 1, out);
}

}  // namespace

std::vector<std::string> split_csv_line(const std::string& line) {
    std::vector<std::string> out;
    std::string field;
    for (char ch : line) {
        if (ch == ',') {
            out.push_back(field);
            field.clear();
        } else if (ch != '\r') {
            field += ch;
        }
    }
    out.push_back(field);
    return out;
}

std::string task_label(const TaskConfig& task) {
    const bool stoch = task.stochastic_sigma == 0.05;
    const bool plain = task.stochastic_sigma == 0 && !task.image;
    // the table names of spec results.md (mapped in spec envs.md)
    if (plain && task.name == "Reacher3D") return "Reacher";
    if (plain && task.name == "Pusher") return "Pusher";
    if (plain && task.name == "AntMazeW") return "Ant Maze (W)";
    if (plain && task.name == "PointMaze") return "Point Maze";
    if (plain && task.name == "AntMaze") return "Ant Maze (U)";
    if (plain && task.name == "AntFall") return "Ant Fall";
    if (stoch && !task.image && task.name == "AntMaze") return "Stoch. AM (U)";
    if (stoch && !task.image && task.name == "AntFall") return "Stoch. Ant Fall";
    if (stoch && task.image && task.name == "AntFourRooms") return "Stoch. Ant FourRooms (Img.)";
    std::string label = task.name;
    if (task.stochastic_sigma > 0) {
        char sigma[32];
        std::snprintf(sigma, sizeof sigma, " stoch %g", task.stochastic_sigma);
        label += sigma;
    }
    if (task.image) label += " img";
    return label;
}

std::string task_file_name(const std::string& label) {
    std::string out;
    for (char ch : label) out += std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
    return out;
}

RunRecord read_run(const std::string& folder) {
    RunRecord run;
    run.folder = folder;
    std::string error;
    if (!read_train_config_file(folder + "/config.txt", run.config, &error)) throw std::runtime_error(error);
    read_evals(folder, &run);
    read_speed(folder, &run);
    read_sweep_record(folder, &run);
    read_timing(folder, &run);
    read_trace(folder, &run);
    return run;
}

std::vector<RunRecord> read_runs(const std::string& root) {
    if (!is_dir(root)) throw std::runtime_error(root + ": not a folder");
    std::vector<std::string> folders;
    find_run_folders(root, 2, &folders);
    std::sort(folders.begin(), folders.end());
    std::vector<RunRecord> runs;
    for (const std::string& f : folders) runs.push_back(read_run(f));
    return runs;
}
