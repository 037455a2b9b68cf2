// Fuzzing of the command lines of bin/train and bin/envs, seeded and bounded: argument lists
// built from valid ones by dropping, repeating, swapping, truncating and inserting flags and
// values (edge numbers, NaN, unknown names, empty and overlong strings, good and bad files),
// each run by fork/exec with a timeout in a scratch folder. Every run must exit 0, or 2 with a
// message on stderr; never a signal, another code or a hang. Training runs always end with
// flags that keep them tiny (20 steps, small networks), so a mutation cannot start a long run.
// Run from the repository root (the programs are bin/train and bin/envs).
#include "core/rng.h"
#include "rl/train_config.h"
#include "tests/check.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <climits>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

using Args = std::vector<std::string>;

constexpr int kTimeoutSeconds = 120;

std::string read_text(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

std::string joined(const Args& args) {
    std::string s;
    for (const std::string& a : args) s += (s.empty() ? "'" : " '") + a.substr(0, 80) + "'";
    return s;
}

struct RunResult {
    bool exited = false;
    int code = -1;
    int signal = 0;
    bool timed_out = false;
    std::string err;
};

// program with args in folder, stdout discarded, stderr captured; killed after the timeout
RunResult run(const std::string& program, const Args& args, const std::string& folder) {
    const std::string err_path = folder + "/stderr.txt";
    const pid_t pid = ::fork();
    CHECK(pid >= 0);
    if (pid == 0) {
        std::vector<char*> argv;
        argv.push_back(const_cast<char*>(program.c_str()));
        for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
        argv.push_back(nullptr);
        const int out = ::open("/dev/null", O_WRONLY);
        const int err = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (out < 0 || err < 0 || ::dup2(out, 1) < 0 || ::dup2(err, 2) < 0 || ::chdir(folder.c_str()) != 0)
            ::_exit(127);
        ::execv(program.c_str(), argv.data());
        ::_exit(127);
    }
    RunResult r;
    int status = 0;
    // poll so that a hang ends in a kill of this child, not of the test
    for (int waited_ms = 0;; waited_ms += 5) {
        const pid_t done = ::waitpid(pid, &status, WNOHANG);
        CHECK(done >= 0);
        if (done == pid) break;
        if (waited_ms >= kTimeoutSeconds * 1000) {
            ::kill(pid, SIGKILL);
            CHECK(::waitpid(pid, &status, 0) == pid);
            r.timed_out = true;
            break;
        }
        ::usleep(5000);
    }
    r.exited = WIFEXITED(status);
    r.code = r.exited ? WEXITSTATUS(status) : -1;
    r.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
    r.err = read_text(err_path);
    return r;
}

struct Tally {
    int runs = 0;
    int ok = 0;
    int bad_input = 0;
};

// runs one case and checks it exited 0, or 2 with a message
void run_checked(const std::string& program, const Args& args, const std::string& folder, Tally* tally) {
    const RunResult r = run(program, args, folder);
    ++tally->runs;
    const bool good = !r.timed_out && r.exited && (r.code == 0 || (r.code == 2 && !r.err.empty()));
    if (!good) {
        std::fprintf(stderr, "%s %s: %s %d\nstderr: %s\n", program.c_str(), joined(args).c_str(),
                     r.timed_out ? "timed out, killed" : r.exited ? "exit code" : "signal",
                     r.exited ? r.code : r.signal, r.err.substr(0, 2000).c_str());
        CHECK(false);
    }
    if (r.code == 0) ++tally->ok;
    else ++tally->bad_input;
}

std::string pick(const std::vector<std::string>& pool, Rng* rng) {
    return pool[size_t(rng->below(pool.size()))];
}

// one edit of an argument list: flags and values dropped, repeated, swapped, truncated,
// replaced or inserted
void mutate_args(Args* args, const std::vector<std::string>& flags, const std::vector<std::string>& values,
                 Rng* rng) {
    const size_t n = args->size();
    const size_t at = size_t(rng->below(n + 1));
    switch (rng->below(9)) {
        case 0:
            if (n) args->erase(args->begin() + long(at % n));
            break;
        case 1:
            if (n) args->insert(args->begin() + long(at), (*args)[at % n]);
            break;
        case 2:
            if (n) std::swap((*args)[at % n], (*args)[size_t(rng->below(n))]);
            break;
        case 3:   // a flag cut short, or written as --key=value
            if (n) {
                std::string& a = (*args)[at % n];
                a = rng->below(2) ? a.substr(0, size_t(rng->below(a.size() + 1))) : a + "=" + pick(values, rng);
            }
            break;
        case 4:
        case 5:   // a value replaced
            if (n) (*args)[at % n] = pick(values, rng);
            break;
        case 6: {   // a known flag inserted, with a value or not
            Args insert = {pick(flags, rng)};
            if (rng->below(3)) insert.push_back(pick(values, rng));
            args->insert(args->begin() + long(at), insert.begin(), insert.end());
            break;
        }
        case 7: {   // random printable or high bytes
            std::string junk(size_t(rng->below(12)), 'x');
            for (char& c : junk) c = char(1 + rng->below(255));
            args->insert(args->begin() + long(at), junk);
            break;
        }
        default:
            args->insert(args->begin() + long(at), pick({"-", "--", "---", "", "-h", "--env", "--=", "-x"}, rng));
            break;
    }
}

std::string absolute(const std::string& path) {
    char buf[PATH_MAX];
    CHECK(::realpath(path.c_str(), buf) != nullptr);
    return buf;
}

}  // namespace

int main() {
    if (::access("bin/train", X_OK) != 0 || ::access("bin/envs", X_OK) != 0) {
        std::fprintf(stderr, "bin/train or bin/envs is missing: build them and run this from the repository root\n");
        return 1;
    }
    const std::string train = absolute("bin/train"), envs = absolute("bin/envs");
    char dir_template[] = "/tmp/test_fuzz_cli_XXXXXX";
    const char* made = ::mkdtemp(dir_template);
    CHECK(made != nullptr);
    const std::string dir = made;

    // files the arguments may name: a good and a bad config, an exported model, a broken model
    {
        std::ofstream(dir + "/good.conf") << "method = hiro\nenv = PointMaze\nlow-gamma = 0.9\n";
        std::ofstream(dir + "/bad.conf") << "low-gamma = nan\n\x01\x02 no equals\n";
        std::ofstream(dir + "/bad.xml") << "<mujoco><worldbody><body><geom type='nope'/></body>";
        Tally setup;
        run_checked(envs, {"--env", "PointMaze", "--export-xml", dir + "/point.xml"}, dir, &setup);
        CHECK(setup.ok == 1);
    }
    const std::vector<std::string> values = {
        "", "0", "-1", "1", "3", "20", "nan", "inf", "-inf", "1e309", "0.5", "9223372036854775808",
        "-9223372036854775808", "2147483648", "1e-9", "PointMaze", "AntMaze", "AntPush", "Reacher3D",
        "Pusher", "NoSuchTask", "hiro", "hidi", "hidi-eps", "dense", "sparse", "default", "yes",
        "/dev/null", "/", dir + "/good.conf", dir + "/bad.conf", dir + "/absent", dir + "/point.xml",
        dir + "/bad.xml", "out.svg", "out.xml", std::string(5000, 'a'), "--steps", "--"};

    // bin/train: every option of the config table plus the program's own flags
    std::vector<std::string> train_flags = {"--config", "--resume", "--force", "--help", "--list-envs", "--image"};
    {
        std::istringstream text(train_config_text(TrainConfig()));
        std::string line;
        while (std::getline(text, line)) train_flags.push_back("--" + line.substr(0, line.find(" = ")));
    }
    const std::vector<Args> train_bases = {
        {"--env", "PointMaze", "--method", "hiro", "--seed", "1"},
        {"--method", "hidi", "--env", "PointMaze", "--gp-refit-every", "10"},
        {"--config", dir + "/good.conf", "--seed", "2"},
        {"--env", "AntMaze", "--method", "hidi-eps", "--reward", "sparse"},
        {"--resume", "run0"},   // the tail's flags may not change on --resume: refused
        {"--help"},
        {"--list-envs"},
    };
    // appended to every training case: tiny runs in a fresh folder
    const auto tiny_run = [&](int k) {
        return Args{"--out", "run" + std::to_string(k), "--steps", "20", "--episode-length", "20",
                    "--eval-every", "20", "--eval-episodes", "1", "--checkpoint-every", "20",
                    "--log-every", "20", "--low-hidden", "8", "--high-hidden", "8",
                    "--diffusion-hidden", "8", "--low-buffer", "500", "--high-buffer", "500",
                    "--gp-inducing", "4", "--gp-data", "16", "--low-batch", "8", "--high-batch", "8",
                    "--threads", "1"};
    };
    Rng rng(31337);
    Tally train_tally;
    for (int k = 0; k < 120; ++k) {
        Args args = train_bases[size_t(rng.below(train_bases.size()))];
        for (uint64_t m = rng.below(4); m > 0; --m) mutate_args(&args, train_flags, values, &rng);
        const Args tail = tiny_run(k);
        args.insert(args.end(), tail.begin(), tail.end());
        run_checked(train, args, dir, &train_tally);
    }
    // a bad flag after the tiny tail, and an unknown flag alone, are refused
    {
        Tally refused;
        Args args = tiny_run(1000);
        args.push_back("--no-such-flag");
        run_checked(train, args, dir, &refused);
        run_checked(train, {"--steps", "nan"}, dir, &refused);
        CHECK(refused.bad_input == 2);
    }

    // bin/envs
    const std::vector<std::string> envs_flags = {
        "--list", "--env", "--info", "--export-xml", "--svg", "--rollout-steps", "--seed", "--reward",
        "--stochastic", "--image", "--manual-collision", "--episode-length", "--early-stop", "--xml", "--help"};
    const std::vector<Args> envs_bases = {
        {"--list"},
        {"--env", "PointMaze", "--info"},
        {"--env", "AntMaze", "--svg", "map.svg", "--seed", "4"},
        {"--env", "Reacher3D", "--export-xml", "r.xml"},
        {"--env", "PointMaze", "--xml", dir + "/point.xml", "--info"},
        {"--env", "AntPush", "--image", "--stochastic", "0.05", "--info"},
    };
    Tally envs_tally;
    for (int k = 0; k < 80; ++k) {
        Args args = envs_bases[size_t(rng.below(envs_bases.size()))];
        for (uint64_t m = rng.below(4); m > 0; --m) mutate_args(&args, envs_flags, values, &rng);
        // a short rollout at most (draws need --svg; without it this is refused)
        args.push_back("--rollout-steps");
        args.push_back(rng.below(2) ? "0" : "3");
        run_checked(envs, args, dir, &envs_tally);
    }

    std::printf("cli fuzz: bin/train %d runs (%d exit 0, %d exit 2), bin/envs %d runs (%d exit 0, %d exit 2)\n",
                train_tally.runs, train_tally.ok, train_tally.bad_input, envs_tally.runs, envs_tally.ok,
                envs_tally.bad_input);
    CHECK(train_tally.ok > 0 && train_tally.bad_input > 0 && envs_tally.ok > 0 && envs_tally.bad_input > 0);
    CHECK(std::system(("rm -rf '" + dir + "'").c_str()) == 0);
    return 0;
}
