// bin/report: reads the run folders under RUNS_DIR and writes the results table and pictures.
//   bin/report RUNS_DIR [--at STEPS] [--out DIR] [--seed N] [--resamples N]
// Writes into DIR (default RUNS_DIR): report.md, results.csv, curves_<task>.svg and
// subgoals_<task>.svg. Bad input: a message and exit code 2.
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/parse.h"
#include "env/task.h"
#include "core/files.h"
#include "rl/report_plots.h"
#include "rl/report_runs.h"
#include "rl/report_table.h"

namespace {

struct BadInput : std::runtime_error {
    using std::runtime_error::runtime_error;
};

void print_help() {
    std::printf(
        "usage: report RUNS_DIR [--at STEPS] [--out DIR] [--seed N] [--resamples N]\n"
        "Reads every run folder (config.txt + eval.csv) under RUNS_DIR, two levels deep, and writes\n"
        "report.md, results.csv, curves_<task>.svg and subgoals_<task>.svg into DIR (default RUNS_DIR).\n\n"
        "  --at STEPS       step budget of the table (default: per task, the last step every run reached)\n"
        "  --out DIR        where to write (created if missing)\n"
        "  --seed N         seed of the bootstrap resampling (default 1)\n"
        "  --resamples N    bootstrap resamples (default 2000)\n");
}

std::string shell_word(const std::string& s) {
    if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-./=:,+") ==
                          std::string::npos)
        return s;
    std::string out = "'";
    for (char ch : s) out += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
    return out + "'";
}

}  // namespace

int main(int argc, char** argv) {
    std::string runs_dir, out_dir;
    ReportOptions options;
    std::string command = "bin/report";
    try {
        for (int i = 1; i < argc; ++i) {
            const std::string arg = argv[i];
            command += " " + shell_word(arg);
            if (arg == "--help" || arg == "-h") {
                print_help();
                return 0;
            }
            const auto value = [&]() -> std::string {
                if (i + 1 >= argc) throw BadInput(arg + " needs a value");
                command += " " + shell_word(argv[i + 1]);
                return argv[++i];
            };
            if (arg == "--at") {
                int64_t at = 0;
                const std::string v = value();
                if (!parse_int64(v, &at) || at <= 0) throw BadInput("--at wants a positive step count, got '" + v + "'");
                options.at = at;
            } else if (arg == "--out") {
                out_dir = value();
            } else if (arg == "--seed") {
                const std::string v = value();
                if (!parse_uint64(v, &options.seed)) throw BadInput("--seed wants a non-negative integer, got '" + v + "'");
            } else if (arg == "--resamples") {
                int64_t n = 0;
                const std::string v = value();
                if (!parse_int64(v, &n) || n < 10 || n > 1000000)
                    throw BadInput("--resamples wants an integer in [10, 1000000], got '" + v + "'");
                options.resamples = int(n);
            } else if (arg.rfind("--", 0) == 0) {
                throw BadInput("unknown option '" + arg + "' (see --help)");
            } else if (runs_dir.empty()) {
                runs_dir = arg;
            } else {
                throw BadInput("unexpected argument '" + arg + "' (see --help)");
            }
        }
        if (runs_dir.empty()) throw BadInput("needs RUNS_DIR (see --help)");
        if (out_dir.empty()) out_dir = runs_dir;
        std::string error;
        if (!make_dirs(out_dir, &error)) throw BadInput(error);
        const auto write = [&](const std::string& path, const std::string& text) {
            if (!write_file_atomic(path, text, &error)) throw BadInput(error);
        };

        const std::vector<RunRecord> runs = read_runs(runs_dir);
        if (runs.empty()) throw BadInput(runs_dir + ": no run folders (config.txt + eval.csv) found");
        const Report rep = build_report(runs, options);
        write(out_dir + "/report.md", report_markdown(rep, command));
        write(out_dir + "/results.csv", report_csv(rep));

        // the pictures of each task
        for (const std::string& task : rep.tasks) {
            std::vector<const RunRecord*> of_task;
            for (const RunRecord& r : runs)
                if (task_label(r.config.task) == task) of_task.push_back(&r);
            const std::string file = task_file_name(task);
            write(out_dir + "/curves_" + file + ".svg", curves_svg(task, of_task, options));

            // one traced run per method, with its manager period
            const auto env = make_task(of_task.front()->config.task);
            std::vector<const RunRecord*> traced;
            std::vector<int> periods;
            for (const std::string& method : rep.methods) {
                for (const RunRecord* r : of_task) {
                    if (r->config.method != method || !r->has_trace) continue;
                    traced.push_back(r);
                    periods.push_back(r->config.manager_period > 0 ? r->config.manager_period
                                                                   : env->info().manager_period);
                    break;
                }
            }
            write(out_dir + "/subgoals_" + file + ".svg", subgoals_svg(task, env->map(), traced, periods));
        }
        std::printf("report: %zu runs, %zu tasks; wrote %s/report.md, results.csv and the pictures\n", runs.size(),
                    rep.tasks.size(), out_dir.c_str());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "report: %s\n", e.what());
        return 2;
    }
    return 0;
}
