// The results table of bin/report (spec results.md): per task and method, the IQM of the
// evaluation success rate at a step budget with its 95% stratified bootstrap interval, the
// published value beside it, subgoal reachability and overhead; as Markdown and as CSV.
//
//   ReportOptions opt;                 // budget 0: per task, the last step every run reached
//   opt.at = 3000000;
//   Report rep = build_report(read_runs("runs/sweep1"), opt);
//   write(report_markdown(rep, "bin/report runs/sweep1 --at 3000000"), report_csv(rep));
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/stats.h"
#include "rl/report_runs.h"

struct ReportOptions {
    int64_t at = 0;            // step budget; 0: per task, the smallest last evaluation step
    int window = 3;            // evaluations averaged per run at the budget
    int resamples = 2000;      // bootstrap resamples
    double confidence = 0.95;
    uint64_t seed = 1;         // of the bootstrap draws
};

// a mean over runs with its bootstrap interval; runs == 0: nothing recorded
struct RunMean {
    int runs = 0;
    BootstrapInterval value;
};

struct ReportCell {
    std::string task, method;
    int64_t at = 0;                // the budget used
    int runs = 0;                  // runs counted at the budget
    int short_runs = 0;            // runs of this cell that stop before it (not counted)
    std::vector<double> scores;    // (runs) each counted run's success at the budget
    BootstrapInterval iqm;         // IQM of scores with its percentile interval
    std::string published;         // the spec's value, or empty
    RunMean reachability;          // mean distance subgoal -> reached point, same evaluations
    RunMean subgoal_length;        // mean subgoal norm, same evaluations (runs that record it)
    RunMean subgoal_saturated;     // fraction of subgoal components at the bound, likewise
    RunMean decision_ms;           // mean high-level decision time
    RunMean steps_per_s;           // training speed
    RunMean peak_rss_mb;           // peak resident memory of the training process
};

// one method over every task it was run on: IQM of all runs' scores, resampled within tasks
struct ReportAggregate {
    std::string method;
    int tasks = 0, runs = 0;
    BootstrapInterval iqm;
};

struct Report {
    ReportOptions options;
    std::vector<std::string> tasks;     // in order of first appearance in the spec table, then by name
    std::vector<std::string> methods;   // in bin/train's method order
    std::vector<ReportCell> cells;      // tasks x methods that have runs, task-major
    std::vector<ReportAggregate> aggregates;   // methods run on more than one task
    int runs_with_trace = 0, runs_with_timing = 0, runs_with_memory = 0;
};

// a run's figures at a budget, each the mean over the same evaluations
struct RunScore {
    double success = 0, reachability = 0;
    double subgoal_length = -1, subgoal_saturated = -1;   // < 0: some of those evaluations lack them
};

// a run's score at the budget: the means of its last `window` evaluations at steps
// <= at + eval_every / 2; false if its last such evaluation is before at - eval_every / 2
bool run_score_at(const RunRecord& run, int64_t at, int window, RunScore* score);

// the spec's published value for a task label and method ("0.950 [0.945, 0.955]"), or empty
std::string published_value(const std::string& task, const std::string& method);

Report build_report(const std::vector<RunRecord>& runs, const ReportOptions& options);

// command: the command line that made the report, quoted in it
std::string report_markdown(const Report& report, const std::string& command);
std::string report_csv(const Report& report);
