// bin/sweep: runs a grid of (env, method, seed) as separate bin/train processes, N at a time,
// skipping finished runs and resuming interrupted ones, so a stopped sweep continues where it was.
//   bin/sweep --envs PointMaze,AntMaze --methods hidi,hiro --seeds 1-5 --steps 500000 --out runs/s1
//             [--jobs N] [--threads N] [--train PATH] [--list] [--index K] [--emit slurm|parallel]
//             [-- more bin/train options for every run]
// Run folders are OUT/<env>-<method>-seed<N>; each gets train.log (the output of bin/train) and,
// once finished, sweep.txt (steps, peak memory, CPU and wall time). --emit writes a Slurm job-array
// script (OUT/sweep.slurm) or a GNU parallel command file (OUT/sweep.parallel) whose every task is
// `bin/sweep ... --index K`, the same skip/resume logic for one grid entry. Bad input: exit code 2.
#include <climits>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

#include "core/clock.h"
#include "core/files.h"
#include "core/parse.h"
#include "rl/train_config.h"

namespace {

struct BadInput : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct SweepOptions {
    std::vector<std::string> envs, methods;
    std::vector<uint64_t> seeds;
    int64_t steps = 0;
    std::string out;
    int jobs = 0;        // 0: the number of cores
    int threads = 1;     // --threads of each run
    std::string train;   // the bin/train to run
    std::vector<std::string> train_args;   // after --
    std::string emit;    // "", "slurm" or "parallel"
    int64_t index = -1;  // run only this grid entry
    bool list = false;
};

struct GridEntry {
    std::string env, method;
    uint64_t seed;
    std::string folder;
};

volatile sig_atomic_t g_stop_signal = 0;
void on_stop_signal(int sig) { g_stop_signal = sig; }

void print_help() {
    std::printf(
        "usage: sweep --envs A,B --methods M1,M2 --seeds 1-3 --steps N --out DIR [options] [-- train options]\n"
        "Runs every (env, method, seed) as its own bin/train process in DIR/<env>-<method>-seed<N>,\n"
        "skipping finished runs (sweep.txt present) and resuming interrupted ones (--resume).\n\n"
        "  --envs LIST        comma-separated tasks (bin/train --list-envs)\n"
        "  --methods LIST     comma-separated methods\n"
        "  --seeds LIST       comma-separated seeds or ranges, e.g. 1-5 or 1,3,7\n"
        "  --steps N          environment steps per run\n"
        "  --out DIR          the sweep folder\n"
        "  --jobs N           runs at a time (default: number of cores)\n"
        "  --threads N        --threads of each run (default 1)\n"
        "  --train PATH       the bin/train to run (default: next to this program)\n"
        "  --list             print the grid with each run's state and exit\n"
        "  --index K          run only grid entry K (0-based), in the foreground\n"
        "  --emit slurm       write DIR/sweep.slurm, a job array of the grid (submit with sbatch)\n"
        "  --emit parallel    write DIR/sweep.parallel, one command per line (parallel --jobs N < FILE)\n"
        "  -- ARGS            bin/train options given to every run (e.g. -- --eval-every 1000)\n");
}

std::string absolute(const std::string& path) {
    char buf[PATH_MAX];
    if (!path.empty() && path[0] == '/') return path;
    if (!getcwd(buf, sizeof buf)) throw BadInput("cannot read the current folder");
    return std::string(buf) + "/" + path;
}

std::vector<std::string> split_list(const std::string& text, const std::string& flag) {
    std::vector<std::string> out;
    std::string item;
    std::istringstream in(text);
    while (std::getline(in, item, ','))
        if (!item.empty()) out.push_back(item);
    if (out.empty()) throw BadInput(flag + " wants a comma-separated list, got '" + text + "'");
    return out;
}

std::vector<uint64_t> parse_seeds(const std::string& text) {
    std::vector<uint64_t> out;
    for (const std::string& item : split_list(text, "--seeds")) {
        const size_t dash = item.find('-');
        uint64_t a = 0, b = 0;
        const bool ok = dash == std::string::npos
                            ? parse_uint64(item, &a) && (b = a, true)
                            : parse_uint64(item.substr(0, dash), &a) && parse_uint64(item.substr(dash + 1), &b);
        if (!ok || b < a || b - a > 100000) throw BadInput("--seeds: bad seed or range '" + item + "'");
        for (uint64_t s = a; s <= b; ++s) out.push_back(s);
    }
    return out;
}

std::string shell_word(const std::string& s) {
    if (!s.empty() &&
        s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-./=:,+") == std::string::npos)
        return s;
    std::string out = "'";
    for (char ch : s) out += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
    return out + "'";
}

SweepOptions parse_args(int argc, char** argv) {
    SweepOptions o;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg == "--") {
            o.train_args.assign(argv + i + 1, argv + argc);
            break;
        }
        if (arg == "--help" || arg == "-h") {
            print_help();
            std::exit(0);
        }
        if (arg == "--list") {
            o.list = true;
            continue;
        }
        if (i + 1 >= argc) throw BadInput(arg + " needs a value (see --help)");
        const std::string v = argv[++i];
        int64_t n = 0;
        if (arg == "--envs") {
            o.envs = split_list(v, arg);
        } else if (arg == "--methods") {
            o.methods = split_list(v, arg);
        } else if (arg == "--seeds") {
            o.seeds = parse_seeds(v);
        } else if (arg == "--steps") {
            if (!parse_int64(v, &n) || n <= 0) throw BadInput("--steps wants a positive integer, got '" + v + "'");
            o.steps = n;
        } else if (arg == "--out") {
            o.out = v;
        } else if (arg == "--jobs" || arg == "--threads") {
            if (!parse_int64(v, &n) || n < 1 || n > 4096) throw BadInput(arg + " wants an integer in [1, 4096], got '" + v + "'");
            (arg == "--jobs" ? o.jobs : o.threads) = int(n);
        } else if (arg == "--train") {
            o.train = v;
        } else if (arg == "--emit") {
            if (v != "slurm" && v != "parallel") throw BadInput("--emit wants slurm or parallel, got '" + v + "'");
            o.emit = v;
        } else if (arg == "--index") {
            if (!parse_int64(v, &n) || n < 0) throw BadInput("--index wants a non-negative integer, got '" + v + "'");
            o.index = n;
        } else {
            throw BadInput("unknown option '" + arg + "' (see --help)");
        }
    }
    if (o.envs.empty() || o.methods.empty() || o.seeds.empty() || o.steps <= 0 || o.out.empty())
        throw BadInput("needs --envs, --methods, --seeds, --steps and --out (see --help)");
    for (const std::string& m : o.methods) {
        bool known = false;
        for (const std::string& name : method_names()) known |= name == m;
        if (!known) throw BadInput("--methods: unknown method '" + m + "'");
    }
    // every option a run gets must be one bin/train knows, checked here rather than in N failures
    TrainConfig probe;
    for (size_t k = 0; k < o.train_args.size(); ++k) {
        const std::string& a = o.train_args[k];
        if (a.rfind("--", 0) != 0) throw BadInput("after --: expected an option, got '" + a + "'");
        const std::string key = a.substr(2);
        for (const char* owned : {"env", "method", "seed", "steps", "out", "threads", "resume", "force", "config"})
            if (key == owned) throw BadInput("after --: --" + key + " is set by bin/sweep itself");
        bool takes_value = true;
        if (!find_train_option(key, &takes_value)) throw BadInput("after --: unknown bin/train option '" + a + "'");
        std::string value = "1", error;
        if (takes_value) {
            if (k + 1 >= o.train_args.size()) throw BadInput("after --: " + a + " needs a value");
            value = o.train_args[++k];
        }
        if (!set_train_option(probe, key, value, &error)) throw BadInput("after --: " + error);
    }
    if (o.jobs == 0) o.jobs = int(std::max(1L, sysconf(_SC_NPROCESSORS_ONLN)));
    if (o.train.empty()) {
        char self[PATH_MAX];
        const ssize_t len = readlink("/proc/self/exe", self, sizeof self - 1);
        if (len <= 0) throw BadInput("cannot find this program's folder: give --train PATH");
        self[len] = '\0';
        std::string dir = self;
        o.train = dir.substr(0, dir.rfind('/')) + "/train";
    }
    if (access(o.train.c_str(), X_OK) != 0) throw BadInput(o.train + ": not an executable (give --train PATH)");
    o.train = absolute(o.train);
    o.out = absolute(o.out);
    return o;
}

std::vector<GridEntry> make_grid(const SweepOptions& o) {
    std::vector<GridEntry> grid;
    for (const std::string& env : o.envs)
        for (const std::string& method : o.methods)
            for (uint64_t seed : o.seeds)
                grid.push_back({env, method, seed, o.out + "/" + env + "-" + method + "-seed" + std::to_string(seed)});
    return grid;
}

// the steps recorded by sweep.txt, or -1 when the run has not finished under bin/sweep
int64_t finished_steps(const GridEntry& e) {
    std::ifstream in(e.folder + "/sweep.txt");
    std::string line;
    while (std::getline(in, line)) {
        int64_t n = 0;
        if (line.rfind("steps = ", 0) == 0 && parse_int64(line.substr(8), &n)) return n;
    }
    return -1;
}

enum class RunState { finished, resumable, restart, fresh };

RunState run_state(const GridEntry& e, int64_t steps) {
    if (finished_steps(e) >= steps) return RunState::finished;
    if (path_exists(e.folder + "/checkpoint.bin")) return RunState::resumable;
    if (path_exists(e.folder + "/config.txt")) return RunState::restart;   // stopped before its first checkpoint
    return RunState::fresh;
}

const char* state_name(RunState s) {
    switch (s) {
    case RunState::finished: return "finished";
    case RunState::resumable: return "resume";
    case RunState::restart: return "restart";
    case RunState::fresh: return "new";
    }
    return "";
}

// the bin/train command line for an entry in its current state
std::vector<std::string> train_command(const SweepOptions& o, const GridEntry& e, RunState state) {
    std::vector<std::string> cmd = {o.train};
    const std::string steps = std::to_string(o.steps), threads = std::to_string(o.threads);
    if (state == RunState::resumable) {
        cmd.insert(cmd.end(), {"--resume", e.folder, "--steps", steps, "--threads", threads});
        return cmd;
    }
    cmd.insert(cmd.end(), {"--env", e.env, "--method", e.method, "--seed", std::to_string(e.seed), "--steps", steps,
                           "--threads", threads, "--out", e.folder});
    cmd.insert(cmd.end(), o.train_args.begin(), o.train_args.end());
    if (state == RunState::restart) cmd.push_back("--force");
    return cmd;
}

// starts bin/train for an entry with its output appended to the entry's train.log
pid_t start_run(const SweepOptions& o, const GridEntry& e, RunState state) {
    if (std::string error; !make_dirs(e.folder, &error)) throw BadInput(error);
    const std::vector<std::string> cmd = train_command(o, e, state);
    const std::string log = e.folder + "/train.log";
    std::fflush(stdout);
    const pid_t pid = fork();
    if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
    if (pid == 0) {
        const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
        if (fd >= 0) {
            dup2(fd, 1);
            dup2(fd, 2);
            close(fd);
        }
        std::vector<char*> args;
        for (const std::string& a : cmd) args.push_back(const_cast<char*>(a.c_str()));
        args.push_back(nullptr);
        execv(args[0], args.data());
        std::fprintf(stderr, "sweep: cannot run %s: %s\n", args[0], std::strerror(errno));
        _exit(127);
    }
    return pid;
}

void write_sweep_record(const GridEntry& e, int64_t steps, const rusage& usage, double wall) {
    const std::string path = e.folder + "/sweep.txt", tmp = path + ".tmp";
    std::ofstream out(tmp, std::ios::trunc);
    out << "# written by bin/sweep when the run finished; figures are of its last bin/train process\n";
    out << "steps = " << steps << "\n";
    out << "peak_rss_kb = " << usage.ru_maxrss << "\n";
    out << "user_seconds = " << double(usage.ru_utime.tv_sec) + 1e-6 * double(usage.ru_utime.tv_usec) << "\n";
    out << "wall_seconds = " << wall << "\n";
    out.close();
    if (!out || std::rename(tmp.c_str(), path.c_str()) != 0)
        throw std::runtime_error(path + ": cannot write: " + std::strerror(errno));
}

struct Running {
    size_t entry;
    double started;
};

// runs the given grid entries, o.jobs at a time; returns the number that failed
int run_entries(const SweepOptions& o, const std::vector<GridEntry>& grid, const std::vector<size_t>& todo) {
    std::map<pid_t, Running> running;
    size_t next = 0;
    int failed = 0, done = 0;
    while (next < todo.size() || !running.empty()) {
        // start runs while slots are free
        while (!g_stop_signal && next < todo.size() && int(running.size()) < o.jobs) {
            const GridEntry& e = grid[todo[next]];
            const RunState state = run_state(e, o.steps);
            std::printf("sweep: start %s (%s)\n", e.folder.c_str(), state_name(state));
            running[start_run(o, e, state)] = {todo[next], now_seconds()};
            ++next;
        }
        if (g_stop_signal) next = todo.size();
        if (running.empty()) break;
        int status = 0;
        rusage usage;
        const pid_t pid = wait4(-1, &status, 0, &usage);
        if (pid < 0) {
            if (errno != EINTR) throw std::runtime_error(std::string("wait: ") + std::strerror(errno));
            // stopping: pass the signal on; the runs keep their last checkpoints
            for (const auto& [child, r] : running) kill(child, SIGTERM);
            continue;
        }
        auto it = running.find(pid);
        if (it == running.end()) continue;
        const GridEntry& e = grid[it->second.entry];
        if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
            write_sweep_record(e, o.steps, usage, now_seconds() - it->second.started);
            ++done;
            std::printf("sweep: done %s (%zu of %zu left)\n", e.folder.c_str(),
                        todo.size() - next + running.size() - 1, todo.size());
        } else if (g_stop_signal) {
            std::printf("sweep: stopped %s (its last checkpoint is kept)\n", e.folder.c_str());
        } else {
            ++failed;
            std::printf("sweep: FAILED %s (%s %d; see %s/train.log)\n", e.folder.c_str(),
                        WIFEXITED(status) ? "exit code" : "signal",
                        WIFEXITED(status) ? WEXITSTATUS(status) : WTERMSIG(status), e.folder.c_str());
        }
        std::fflush(stdout);
        running.erase(it);
    }
    if (g_stop_signal) std::printf("sweep: stopped; run the same command again to continue\n");
    return failed + (g_stop_signal ? 1 : 0);
}

// the arguments that name the grid, for the emitted scripts
std::string grid_arguments(const SweepOptions& o) {
    const auto join = [](const std::vector<std::string>& v) {
        std::string s;
        for (const std::string& x : v) s += (s.empty() ? "" : ",") + x;
        return s;
    };
    std::string seeds;
    for (uint64_t s : o.seeds) seeds += (seeds.empty() ? "" : ",") + std::to_string(s);
    std::string args = "--envs " + shell_word(join(o.envs)) + " --methods " + shell_word(join(o.methods)) +
                       " --seeds " + seeds + " --steps " + std::to_string(o.steps) + " --threads " +
                       std::to_string(o.threads) + " --out " + shell_word(o.out) + " --train " + shell_word(o.train);
    if (!o.train_args.empty()) {
        args += " --";
        for (const std::string& a : o.train_args) args += " " + shell_word(a);
    }
    return args;
}

void write_script(const std::string& path, const std::string& text) {
    std::ofstream out(path, std::ios::trunc);
    out << text;
    out.close();
    if (!out || chmod(path.c_str(), 0755) != 0) throw BadInput(path + ": cannot write");
}

void emit(const SweepOptions& o, const std::vector<GridEntry>& grid, const std::string& self) {
    if (std::string error; !make_dirs(o.out, &error)) throw BadInput(error);
    // --index goes before the grid, whose end may be the options passed through to bin/train
    const std::string grid_args = grid_arguments(o);
    if (o.emit == "slurm") {
        const std::string path = o.out + "/sweep.slurm";
        std::string s = "#!/bin/bash\n";
        s += "#SBATCH --job-name=hidi-sweep\n";
        s += "#SBATCH --array=0-" + std::to_string(grid.size() - 1) + "\n";
        s += "#SBATCH --ntasks=1\n";
        s += "#SBATCH --cpus-per-task=" + std::to_string(o.threads) + "\n";
        s += "#SBATCH --output=" + o.out + "/slurm-%A_%a.out\n";
        s += "# one array task per (env, method, seed); each skips a finished run and resumes an interrupted one\n";
        s += "exec " + shell_word(self) + " --index \"$SLURM_ARRAY_TASK_ID\" " + grid_args + "\n";
        write_script(path, s);
        std::printf("sweep: wrote %s (%zu array tasks); submit with: sbatch %s\n", path.c_str(), grid.size(),
                    path.c_str());
    } else {
        const std::string path = o.out + "/sweep.parallel";
        std::string s;
        for (size_t k = 0; k < grid.size(); ++k) s += shell_word(self) + " --index " + std::to_string(k) + " " + grid_args + "\n";
        write_script(path, s);
        std::printf("sweep: wrote %s (%zu commands); run with: parallel --jobs %d < %s\n", path.c_str(), grid.size(),
                    o.jobs, path.c_str());
    }
}

}  // namespace

int main(int argc, char** argv) {
    SweepOptions o;
    std::vector<GridEntry> grid;
    try {
        o = parse_args(argc, argv);
        grid = make_grid(o);
        if (o.index >= int64_t(grid.size()))
            throw BadInput("--index " + std::to_string(o.index) + " is past the grid's " +
                           std::to_string(grid.size()) + " entries");
        if (o.list) {
            for (size_t k = 0; k < grid.size(); ++k)
                std::printf("%4zu  %-9s %s\n", k, state_name(run_state(grid[k], o.steps)), grid[k].folder.c_str());
            return 0;
        }
        if (!o.emit.empty()) {
            emit(o, grid, absolute(argv[0]));
            return 0;
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "sweep: %s\n", e.what());
        return 2;
    }

    struct sigaction sa;
    std::memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_stop_signal;   // no SA_RESTART: wait4 returns EINTR
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    try {
        if (std::string error; !make_dirs(o.out, &error)) throw BadInput(error);
        std::vector<size_t> todo;
        size_t skipped = 0;
        for (size_t k = 0; k < grid.size(); ++k) {
            if (o.index >= 0 && int64_t(k) != o.index) continue;
            if (run_state(grid[k], o.steps) == RunState::finished) ++skipped;
            else todo.push_back(k);
        }
        std::printf("sweep: %zu runs, %zu finished already, %zu to run, %d at a time\n",
                    o.index >= 0 ? size_t(1) : grid.size(), skipped, todo.size(), o.jobs);
        const int failed = run_entries(o, grid, todo);
        std::printf("sweep: %s\n", failed == 0 ? "all runs finished" : "some runs did not finish (see above)");
        return failed == 0 ? 0 : 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "sweep: %s\n", e.what());
        return 1;
    }
}
