#include "rl/report_table.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace {

// spec results.md: the main table (HIDI and HIRO columns, the methods we run) and the ablations
struct Published {
    const char* task;
    const char* method;
    const char* value;
};
const Published kPublished[] = {
    {"Reacher", "hidi", "0.950 [0.945, 0.955]"},
    {"Reacher", "hiro", "0.809 [0.790, 0.827]"},
    {"Pusher", "hidi", "0.621 [0.604, 0.637]"},
    {"Pusher", "hiro", "0.229 [0.178, 0.281]"},
    {"Ant Maze (W)", "hidi", "0.899 [0.881, 0.917]"},
    {"Ant Maze (W)", "hiro", "0.449 [0.423, 0.476]"},
    {"Point Maze", "hidi", "1.000 [1.000, 1.000]"},
    {"Point Maze", "hiro", "0.779 [0.754, 0.806]"},
    {"Ant Maze (U)", "hidi", "0.908 [0.881, 0.936]"},
    {"Ant Maze (U)", "hiro", "0.779 [0.754, 0.806]"},
    {"Stoch. AM (U)", "hidi", "0.910 [0.906, 0.914]"},
    {"Stoch. AM (U)", "hiro", "0.750 [0.724, 0.777]"},
    {"Stoch. Ant Fall", "hidi", "0.759 [0.742, 0.776]"},
    {"Stoch. Ant Fall", "hiro", "0.021 [0.000, 0.044]"},
    {"Stoch. Ant FourRooms (Img.)", "hidi", "0.489 [0.464, 0.516]"},
    {"Stoch. Ant FourRooms (Img.)", "hiro", "0.000 [0.000, 0.000]"},
    {"Ant Fall", "hidi", "0.84 ± 0.02 (ablation table)"},
    {"Ant Fall", "hidi-a", "0.76 ± 0.03 (ablation table)"},
    {"Ant Fall", "hidi-eps", "0.71 ± 0.12 (ablation table)"},
    {"Ant Fall", "hiro-gp", "0.67 ± 0.02 (ablation table)"},
    {"Ant Fall", "hiro", "0.51 ± 0.03 (ablation table)"},
};
const char* kTaskOrder[] = {"Reacher",       "Pusher",          "Ant Maze (W)", "Point Maze",
                            "Ant Maze (U)",  "Stoch. AM (U)",   "Stoch. Ant Fall",
                            "Stoch. Ant FourRooms (Img.)", "Ant Fall"};

int task_rank(const std::string& task) {
    const int n = int(sizeof kTaskOrder / sizeof kTaskOrder[0]);
    for (int i = 0; i < n; ++i)
        if (task == kTaskOrder[i]) return i;
    return n;
}

int method_rank(const std::string& method) {
    const std::vector<std::string>& names = method_names();
    return int(std::find(names.begin(), names.end(), method) - names.begin());
}

// mean of values with its bootstrap interval
RunMean mean_over_runs(const std::vector<double>& values, const ReportOptions& o) {
    RunMean m;
    m.runs = int(values.size());
    if (values.empty()) return m;
    std::string error;
    stratified_bootstrap({values}, sample_mean, o.resamples, o.confidence, o.seed, &m.value, &error);
    return m;
}

std::string fixed(double v, int decimals) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    return buf;
}

std::string interval_text(const BootstrapInterval& b, int decimals) {
    return fixed(b.estimate, decimals) + " [" + fixed(b.lo, decimals) + ", " + fixed(b.hi, decimals) + "]";
}

std::string mean_text(const RunMean& m, int decimals) {
    return m.runs == 0 ? "not recorded" : interval_text(m.value, decimals);
}

std::string csv_number(const RunMean& m, double BootstrapInterval::*field) {
    return m.runs == 0 ? "" : fixed(m.value.*field, 6);
}

}  // namespace

bool run_score_at(const RunRecord& run, int64_t at, int window, RunScore* score) {
    const int64_t half = run.config.eval_every / 2;
    std::vector<const EvalRow*> upto;
    for (const EvalRow& e : run.evals)
        if (e.step <= at + half) upto.push_back(&e);
    if (upto.empty() || upto.back()->step < at - half) return false;
    const size_t n = std::min(upto.size(), size_t(std::max(window, 1)));
    double s = 0, r = 0, length = 0, saturated = 0;
    bool subgoal_columns = true;
    for (size_t k = upto.size() - n; k < upto.size(); ++k) {
        const EvalRow& e = *upto[k];
        s += e.success_rate, r += e.reachability, length += e.subgoal_length, saturated += e.subgoal_saturated;
        subgoal_columns = subgoal_columns && e.subgoal_length >= 0 && e.subgoal_saturated >= 0;
    }
    *score = RunScore();
    score->success = s / double(n);
    score->reachability = r / double(n);
    if (subgoal_columns) {
        score->subgoal_length = length / double(n);
        score->subgoal_saturated = saturated / double(n);
    }
    return true;
}

std::string published_value(const std::string& task, const std::string& method) {
    for (const Published& p : kPublished)
        if (task == p.task && method == p.method) return p.value;
    return "";
}

Report build_report(const std::vector<RunRecord>& runs, const ReportOptions& options) {
    Report rep;
    rep.options = options;
    // group runs by task and method
    std::map<std::pair<std::string, std::string>, std::vector<const RunRecord*>> groups;
    std::map<std::string, int64_t> budget;   // per task
    for (const RunRecord& r : runs) {
        const std::string task = task_label(r.config.task);
        groups[{task, r.config.method}].push_back(&r);
        if (std::find(rep.tasks.begin(), rep.tasks.end(), task) == rep.tasks.end()) rep.tasks.push_back(task);
        if (std::find(rep.methods.begin(), rep.methods.end(), r.config.method) == rep.methods.end())
            rep.methods.push_back(r.config.method);
        // default budget: the smallest last evaluation step among the task's runs
        if (!r.evals.empty()) {
            const int64_t last = r.evals.back().step;
            auto it = budget.find(task);
            if (it == budget.end() || last < it->second) budget[task] = last;
        }
        rep.runs_with_trace += r.has_trace;
        rep.runs_with_timing += r.decision_ms >= 0;
        rep.runs_with_memory += r.peak_rss_kb >= 0;
    }
    std::stable_sort(rep.tasks.begin(), rep.tasks.end(), [](const std::string& a, const std::string& b) {
        return task_rank(a) != task_rank(b) ? task_rank(a) < task_rank(b) : a < b;
    });
    std::stable_sort(rep.methods.begin(), rep.methods.end(), [](const std::string& a, const std::string& b) {
        return method_rank(a) != method_rank(b) ? method_rank(a) < method_rank(b) : a < b;
    });

    for (const std::string& task : rep.tasks) {
        for (const std::string& method : rep.methods) {
            auto it = groups.find({task, method});
            if (it == groups.end()) continue;
            ReportCell cell;
            cell.task = task;
            cell.method = method;
            cell.at = options.at > 0 ? options.at : budget[task];
            cell.published = published_value(task, method);
            std::vector<double> reach, length, saturated, decision, speed, memory;
            for (const RunRecord* r : it->second) {
                RunScore score;
                if (!run_score_at(*r, cell.at, options.window, &score)) {
                    ++cell.short_runs;
                    continue;
                }
                cell.scores.push_back(score.success);
                reach.push_back(score.reachability);
                if (score.subgoal_length >= 0) length.push_back(score.subgoal_length);
                if (score.subgoal_saturated >= 0) saturated.push_back(score.subgoal_saturated);
                if (r->decision_ms >= 0) decision.push_back(r->decision_ms);
                if (r->steps_per_s >= 0) speed.push_back(r->steps_per_s);
                if (r->peak_rss_kb >= 0) memory.push_back(double(r->peak_rss_kb) / 1024.0);
            }
            cell.runs = int(cell.scores.size());
            if (cell.runs > 0) {
                std::string error;
                stratified_bootstrap({cell.scores}, interquartile_mean, options.resamples, options.confidence,
                                     options.seed, &cell.iqm, &error);
            }
            cell.reachability = mean_over_runs(reach, options);
            cell.subgoal_length = mean_over_runs(length, options);
            cell.subgoal_saturated = mean_over_runs(saturated, options);
            cell.decision_ms = mean_over_runs(decision, options);
            cell.steps_per_s = mean_over_runs(speed, options);
            cell.peak_rss_mb = mean_over_runs(memory, options);
            rep.cells.push_back(cell);
        }
    }

    // each method over its tasks, resampling runs within each task
    for (const std::string& method : rep.methods) {
        std::vector<std::vector<double>> strata;
        ReportAggregate agg;
        agg.method = method;
        for (const ReportCell& c : rep.cells)
            if (c.method == method && c.runs > 0) strata.push_back(c.scores), agg.runs += c.runs;
        agg.tasks = int(strata.size());
        if (agg.tasks < 2) continue;
        std::string error;
        stratified_bootstrap(strata, interquartile_mean, options.resamples, options.confidence, options.seed,
                             &agg.iqm, &error);
        rep.aggregates.push_back(agg);
    }
    return rep;
}

std::string report_markdown(const Report& rep, const std::string& command) {
    const ReportOptions& o = rep.options;
    const std::string ci = fixed(100 * o.confidence, 0) + "%";
    std::string md = "# Results\n\nMade by `" + command + "`.\n\n";
    md += "Success at a step budget: for each run, the mean success rate of its last " + std::to_string(o.window) +
          " evaluations up to the budget; per task and method, the interquartile mean (IQM, mean of the middle "
          "50% of runs) with a " + ci + " stratified percentile bootstrap interval (" + std::to_string(o.resamples) +
          " resamples of the runs, seed " + std::to_string(o.seed) + "). Runs that stop before the budget are not "
          "counted (column `short`). The published values (spec results.md) are at 3,000,000 steps over 10 runs; "
          "compare them only with rows at that budget.\n\n";

    md += "## Success rate\n\n| task | method | budget (steps) | runs | short | IQM success [" + ci +
          " CI] | published |\n|---|---|---|---|---|---|---|\n";
    for (const ReportCell& c : rep.cells)
        md += "| " + c.task + " | " + c.method + " | " + std::to_string(c.at) + " | " + std::to_string(c.runs) + " | " +
              std::to_string(c.short_runs) + " | " + (c.runs > 0 ? interval_text(c.iqm, 3) : "no run reached it") +
              " | " + (c.published.empty() ? "-" : c.published) + " |\n";
    if (!rep.aggregates.empty()) {
        md += "\nAll tasks of a method together (IQM over every counted run, resampled within each task):\n\n"
              "| method | tasks | runs | IQM success [" + ci + " CI] |\n|---|---|---|---|\n";
        for (const ReportAggregate& a : rep.aggregates)
            md += "| " + a.method + " | " + std::to_string(a.tasks) + " | " + std::to_string(a.runs) + " | " +
                  interval_text(a.iqm, 3) + " |\n";
    }

    md += "\n## Subgoal reachability\n\nMean distance (in achieved-goal units) between each subgoal generated "
          "during evaluation and where the low level actually was c steps later, over the same evaluations as "
          "the success rate; mean over runs with its " + ci + " bootstrap interval. Smaller is more reachable. "
          "Beside it, from runs whose `eval.csv` records them: the mean length of those subgoals (with relative "
          "subgoals, the displacement asked for) and the fraction of their components within 1% of the bound "
          "(a TD3 manager stuck where its tanh saturates shows there).\n\n"
          "| task | method | runs | reachability [" + ci + " CI] | subgoal length | at the bound |\n"
          "|---|---|---|---|---|---|\n";
    for (const ReportCell& c : rep.cells)
        md += "| " + c.task + " | " + c.method + " | " + std::to_string(c.runs) + " | " +
              (c.reachability.runs > 0 ? interval_text(c.reachability.value, 3) : "-") + " | " +
              mean_text(c.subgoal_length, 2) + " | " + mean_text(c.subgoal_saturated, 2) + " |\n";

    md += "\n## Overhead\n\nMean over the counted runs, with " + ci + " bootstrap intervals. High-level decision "
          "time comes from the run's `timing.csv`, peak memory (resident set of the `bin/train` process) from the "
          "`sweep.txt` that `bin/sweep` writes when a run finishes, training speed from `train.csv`.\n\n"
          "| task | method | high-level decision (ms) | training steps/s | peak memory (MB) |\n|---|---|---|---|---|\n";
    for (const ReportCell& c : rep.cells)
        md += "| " + c.task + " | " + c.method + " | " + mean_text(c.decision_ms, 3) + " | " +
              mean_text(c.steps_per_s, 0) + " | " + mean_text(c.peak_rss_mb, 0) + " |\n";
    if (rep.runs_with_timing == 0)
        md += "\nHigh-level decision time: not recorded (no run folder has a `timing.csv`).\n";
    if (rep.runs_with_memory == 0)
        md += "\nPeak memory: not recorded (no run folder has a `sweep.txt`; runs made by `bin/sweep` have one).\n";

    md += "\n## Figures\n\n";
    for (const std::string& task : rep.tasks) {
        const std::string file = task_file_name(task);
        md += "- " + task + ": success vs steps `curves_" + file + ".svg`, subgoals on the map `subgoals_" + file +
              ".svg`\n";
    }
    if (rep.runs_with_trace == 0)
        md += "\nSubgoal pictures show the map only: no run folder has an `eval_trace.csv` (one evaluation "
              "episode with its subgoals).\n";
    return md;
}

std::string report_csv(const Report& rep) {
    std::string csv =
        "task,method,budget_steps,runs,short_runs,iqm_success,iqm_lo,iqm_hi,published,reachability,reachability_lo,"
        "reachability_hi,subgoal_length,subgoal_saturated,decision_ms,steps_per_s,peak_rss_mb\n";
    const auto quoted = [](const std::string& s) { return s.find(',') == std::string::npos ? s : "\"" + s + "\""; };
    for (const ReportCell& c : rep.cells) {
        csv += quoted(c.task) + "," + c.method + "," + std::to_string(c.at) + "," + std::to_string(c.runs) + "," +
               std::to_string(c.short_runs) + ",";
        csv += c.runs > 0 ? fixed(c.iqm.estimate, 6) + "," + fixed(c.iqm.lo, 6) + "," + fixed(c.iqm.hi, 6) : ",,";
        csv += "," + quoted(c.published) + ",";
        csv += csv_number(c.reachability, &BootstrapInterval::estimate) + "," +
               csv_number(c.reachability, &BootstrapInterval::lo) + "," +
               csv_number(c.reachability, &BootstrapInterval::hi) + ",";
        csv += csv_number(c.subgoal_length, &BootstrapInterval::estimate) + "," +
               csv_number(c.subgoal_saturated, &BootstrapInterval::estimate) + ",";
        csv += csv_number(c.decision_ms, &BootstrapInterval::estimate) + "," +
               csv_number(c.steps_per_s, &BootstrapInterval::estimate) + "," +
               csv_number(c.peak_rss_mb, &BootstrapInterval::estimate) + "\n";
    }
    return csv;
}
