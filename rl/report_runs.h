// Reading run folders written by bin/train (and bin/sweep) for bin/report: the resolved config,
// the evaluation rows, training speed and, when recorded, overhead and one evaluation trace.
//
//   std::vector<RunRecord> runs = read_runs("runs/sweep1");   // every folder with a config.txt
//   for (const RunRecord& r : runs) std::printf("%s %zu evals\n", r.folder.c_str(), r.evals.size());
//
// Files read (missing optional files leave their fields unset):
//   config.txt       every option, key = value (required)
//   eval.csv         step,success_rate,mean_return,mean_final_distance,reachability,wall_seconds
//                    (subgoal_length, subgoal_saturated: read when present; older runs lack them)
//   train.csv        ...,steps_per_s,wall_seconds (the steps_per_s column is used)
//   sweep.txt        written by bin/sweep when the run finished: steps, peak_rss_kb, ...
//   timing.csv       step,high_decisions,high_decision_seconds (cumulative; optional)
//   eval_trace.csv   eval_step,t,achieved_x,achieved_y,subgoal_x,subgoal_y (optional): one
//                    evaluation episode, one row per env step
// Malformed files throw std::runtime_error naming the file and line.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "rl/train_config.h"

struct EvalRow {
    int64_t step = 0;
    double success_rate = 0, mean_return = 0, mean_final_distance = 0, reachability = 0, wall_seconds = 0;
    double subgoal_length = -1, subgoal_saturated = -1;   // < 0: not in the file
};

// one evaluation episode: where the agent was at each step and which subgoal it pursued
struct EvalTrace {
    int64_t eval_step = 0;
    std::vector<double> achieved;   // (T x 2) world x, y after each step
    std::vector<double> subgoal;    // (T x 2) the absolute position the active subgoal asks for
};

struct RunRecord {
    std::string folder;
    TrainConfig config;
    std::vector<EvalRow> evals;        // in step order
    double steps_per_s = -1;           // mean of train.csv's steps_per_s column; < 0: absent
    int64_t peak_rss_kb = -1;          // from sweep.txt; < 0: absent
    double decision_ms = -1;           // mean high-level decision time from timing.csv; < 0: absent
    bool has_trace = false;
    EvalTrace trace;
};

// the task label of a config: the spec's table name when it has one (results.md, e.g.
// "Stoch. AM (U)"), else the env name with its variants ("AntPush stoch 0.1")
std::string task_label(const TaskConfig& task);

// a task label as a file name part: letters and digits kept, anything else '_'
std::string task_file_name(const std::string& label);

// one run folder
RunRecord read_run(const std::string& folder);
// every folder below root (root itself included, two levels down) holding config.txt and
// eval.csv, sorted by path
std::vector<RunRecord> read_runs(const std::string& root);

// splits one CSV line at commas (no quoting: bin/train writes none)
std::vector<std::string> split_csv_line(const std::string& line);
