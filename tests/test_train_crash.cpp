// Crash safety of bin/train. A short PointMaze hiro run (the small networks of test_train_resume,
// a checkpoint every episode) is killed with SIGKILL again and again: once as soon as its run
// folder appears (before any checkpoint), at delays a seeded stream picks (some very early), and
// twice as soon as a checkpoint.bin.tmp is being written; after each kill it is continued with --resume DIR,
// or, with no checkpoint yet, started again by the same command with --force (the CLI's answer to
// a folder with config.txt but no checkpoint.bin). After every kill checkpoint.bin is absent or
// a whole file that loads, and its step never goes back; the finished run has the uninterrupted
// run's eval.csv, train.csv and timing.csv (timing columns aside), eval_trace.csv and policy.bin.
// Then the failures of the run folder, for a run resumed from its step-2000 checkpoint:
//   a full disk (RLIMIT_FSIZE below the next checkpoint's size, SIGXFSZ ignored so writes fail
//   with EFBIG) and a read-only folder (0555, as uid 65534 when the test runs as root, since root
//   ignores permissions) stop the run at that checkpoint with exit 1 and a message naming the
//   file and the cause; the previous checkpoint.bin stays byte for byte, no checkpoint.bin.tmp is
//   left, and the run then resumes to the uninterrupted run's eval.csv;
//   read-only CSV files refuse the resume with exit 2; --out under a regular file, at one, or
//   in a read-only folder is refused with exit 2 and names the path.
// The kill points are printed (ms after the start of that attempt, the checkpoint's step).
#include <dirent.h>
#include <fcntl.h>
#include <grp.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "core/rng.h"
#include "core/tensor_file.h"
#include "tests/check.h"
#include "tests/run_files.h"

namespace {

using Args = std::vector<std::string>;

// test_train_resume's run: small networks, an evaluation, a train.csv row and a checkpoint
// every 500 steps, which is every episode
const Args kRun = {"--method",     "hiro", "--env",        "PointMaze", "--seed",           "3",
                   "--low-hidden", "32",   "--high-hidden", "32",       "--eval-every",     "500",
                   "--eval-episodes", "2", "--log-every",   "500",      "--checkpoint-every", "500"};
constexpr int64_t kSteps = 4000;
constexpr uid_t kNobody = 65534;   // the unprivileged user (and group) of the permission checks

// the command line of a fresh run of kRun into out
Args fresh_run(const std::string& program, const std::string& out, int64_t steps) {
    Args a = {program};
    a.insert(a.end(), kRun.begin(), kRun.end());
    a.insert(a.end(), {"--steps", std::to_string(steps), "--out", out});
    return a;
}

bool exists(const std::string& path) {
    struct stat st;
    return stat(path.c_str(), &st) == 0;
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// run b's results equal run a's (timing columns aside)
void check_same_run(const std::string& a, const std::string& b) {
    const std::string eval_a = without_last_columns(read_file(a + "/eval.csv"), 1);
    CHECK(eval_a.size() > 60);
    CHECK(eval_a == without_last_columns(read_file(b + "/eval.csv"), 1));
    CHECK(without_last_columns(read_file(a + "/train.csv"), 2) ==
          without_last_columns(read_file(b + "/train.csv"), 2));
    CHECK(without_last_columns(read_file(a + "/timing.csv"), 1) ==
          without_last_columns(read_file(b + "/timing.csv"), 1));
    CHECK(read_file(a + "/eval_trace.csv") == read_file(b + "/eval_trace.csv"));
    CHECK(read_file(a + "/policy.bin") == read_file(b + "/policy.bin"));
}

// the env step checkpoint.bin was written at, -1 without one; CHECKs that it loads whole
int64_t checkpoint_step(const std::string& dir) {
    const std::string path = dir + "/checkpoint.bin";
    if (!exists(path)) return -1;
    TensorFile f;
    std::string error;
    if (!f.load(path, &error)) std::fprintf(stderr, "%s\n", error.c_str());
    CHECK(error.empty());
    const TensorEntry* counters = f.find("trainer/counters");   // total steps first
    CHECK(counters != nullptr && counters->shape.size() == 1 && counters->shape[0] >= 1);
    std::vector<int64_t> values(size_t(counters->shape[0]));
    CHECK(f.read_i64("trainer/counters", values.data(), counters->shape, &error));
    return values[0];
}

// how a child runs
struct ChildLimits {
    bool unprivileged = false;                // as uid and gid 65534 when the test runs as root
    rlim_t max_file_bytes = RLIM_INFINITY;    // RLIMIT_FSIZE, with SIGXFSZ ignored (writes fail)
};

// in a child: root becomes uid/gid 65534 with no supplementary groups
void become_unprivileged() {
    if (geteuid() != 0) return;
    if (setgroups(0, nullptr) != 0 || setgid(kNobody) != 0 || setuid(kNobody) != 0) _exit(126);
}

// starts argv[0] with argv in a child, stdout to /dev/null and stderr to err_path
pid_t spawn(const Args& argv, const std::string& err_path, const ChildLimits& limits) {
    const pid_t pid = fork();
    CHECK(pid >= 0);
    if (pid > 0) return pid;
    const int out = open("/dev/null", O_WRONLY);
    const int err = open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (out < 0 || err < 0 || dup2(out, 1) < 0 || dup2(err, 2) < 0) _exit(125);
    if (limits.max_file_bytes != RLIM_INFINITY) {
        const rlimit lim = {limits.max_file_bytes, limits.max_file_bytes};
        if (signal(SIGXFSZ, SIG_IGN) == SIG_ERR || setrlimit(RLIMIT_FSIZE, &lim) != 0) _exit(125);
    }
    if (limits.unprivileged) become_unprivileged();
    std::vector<char*> cargv;
    for (const std::string& a : argv) cargv.push_back(const_cast<char*>(a.c_str()));
    cargv.push_back(nullptr);
    execv(cargv[0], cargv.data());
    _exit(127);
}

struct Outcome {
    bool killed = false;   // by our SIGKILL
    int exit_code = -1;    // otherwise: the exit code, or 128 + the signal that ended it
    double ms = 0;         // from the start to the kill or the exit
};

// waits for the child pid, killing it with SIGKILL as soon as due(ms since start) says so
// (polled every 0.1 ms; a null due never kills)
Outcome wait_or_kill(pid_t pid, const std::function<bool(double)>& due) {
    const auto start = std::chrono::steady_clock::now();
    const auto elapsed_ms = [&] {
        return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    };
    int status = 0;
    for (;;) {
        const pid_t r = waitpid(pid, &status, WNOHANG);
        CHECK(r >= 0);
        if (r == pid) break;
        if (due && due(elapsed_ms())) {
            CHECK(kill(pid, SIGKILL) == 0);
            CHECK(waitpid(pid, &status, 0) == pid);
            break;
        }
        usleep(100);
    }
    Outcome o;
    o.ms = elapsed_ms();
    // a kill that comes after the child exited finds a zombie and changes nothing
    o.killed = WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
    o.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return o;
}

// runs argv to its end; its exit code
int run(const Args& argv, const std::string& err_path, const ChildLimits& limits = {}) {
    const Outcome o = wait_or_kill(spawn(argv, err_path, limits), nullptr);
    CHECK(!o.killed);
    return o.exit_code;
}

// a file's identity and modification time (present false if absent)
struct FileMark {
    bool present = false;
    ino_t inode = 0;
    timespec mtime = {};
};

FileMark mark(const std::string& path) {
    FileMark m;
    struct stat st;
    if (stat(path.c_str(), &st) != 0) return m;
    m.present = true;
    m.inode = st.st_ino;
    m.mtime = st.st_mtim;
    return m;
}

// path is present and was (re)written since before was taken
bool written_since(const std::string& path, const FileMark& before) {
    const FileMark now = mark(path);
    return now.present && (!before.present || now.inode != before.inode ||
                           now.mtime.tv_sec != before.mtime.tv_sec || now.mtime.tv_nsec != before.mtime.tv_nsec);
}

// the moments of the kills
enum class KillAt {
    kFolderAppears,     // as soon as config.txt exists (long before the first checkpoint)
    kEarlyDelay,        // a delay of at most a tenth of the uninterrupted run's time
    kDelay,             // 10-60% of the time the remaining steps took in the uninterrupted run
    kCheckpointWrite,   // as soon as checkpoint.bin.tmp is (re)written
};

// 1. kills at pseudo-random moments and continues until the run finishes; its results must be
// the uninterrupted run's (full)
void check_repeated_kills(const std::string& program, const std::string& full, double full_ms,
                          const std::string& dir, const std::string& err) {
    // the kills that land whatever the machine's speed first (the run must not end before them),
    // then the random ones
    const std::vector<KillAt> schedule = {KillAt::kFolderAppears,   KillAt::kEarlyDelay, KillAt::kDelay,
                                          KillAt::kCheckpointWrite, KillAt::kEarlyDelay, KillAt::kCheckpointWrite,
                                          KillAt::kDelay,           KillAt::kDelay,      KillAt::kDelay};
    Rng rng(20240611);
    const std::string tmp = dir + "/checkpoint.bin.tmp";
    int64_t step = -1;   // of the checkpoint before this attempt
    int kills = 0, kills_in_write = 0, kills_before_checkpoint = 0;
    bool asked_cli = false;
    for (size_t attempt = 0;; ++attempt) {
        // the documented way on: --resume with a checkpoint, else the same command with --force
        Args argv = step >= 0 ? Args{program, "--resume", dir} : fresh_run(program, dir, kSteps);
        if (step < 0 && attempt > 0) argv.push_back("--force");
        // after the schedule, a last attempt that is not killed
        std::function<bool(double)> due;
        const FileMark tmp_before = mark(tmp);
        if (attempt < schedule.size()) {
            const double remaining_ms = full_ms * double(kSteps - std::max<int64_t>(step, 0)) / double(kSteps);
            switch (schedule[attempt]) {
                case KillAt::kFolderAppears: due = [&](double) { return exists(dir + "/config.txt"); }; break;
                case KillAt::kCheckpointWrite: due = [&](double) { return written_since(tmp, tmp_before); }; break;
                case KillAt::kEarlyDelay: {
                    const double delay_ms = 0.1 * full_ms * rng.uniform_double();
                    due = [delay_ms](double ms) { return ms >= delay_ms; };
                    break;
                }
                case KillAt::kDelay: {
                    const double delay_ms = (0.1 + 0.5 * rng.uniform_double()) * remaining_ms;
                    due = [delay_ms](double ms) { return ms >= delay_ms; };
                    break;
                }
            }
        }
        const Outcome o = wait_or_kill(spawn(argv, err, {}), due);
        if (!o.killed) {
            if (o.exit_code != 0) std::fprintf(stderr, "attempt %zu: exit %d\n%s", attempt, o.exit_code, read_file(err).c_str());
            CHECK(o.exit_code == 0);
            std::printf("attempt %zu: ran to the end (%.0f ms)\n", attempt, o.ms);
            break;
        }
        const int64_t now = checkpoint_step(dir);   // CHECKs that a present checkpoint loads
        CHECK(now >= step);
        // a checkpoint.bin.tmp this attempt began and never renamed
        const bool in_write = written_since(tmp, tmp_before);
        std::printf("kill %d: %.0f ms into the attempt from step %lld, checkpoint at step %lld%s%s\n", kills + 1, o.ms,
                    (long long)std::max<int64_t>(step, 0), (long long)now,
                    now < 0 ? " (none yet)" : "", in_write ? " (while writing a checkpoint)" : "");
        ++kills;
        kills_in_write += in_write;
        kills_before_checkpoint += now < 0;
        step = now;
        if (step < 0 && exists(dir + "/config.txt") && !asked_cli) {
            // a folder with config.txt and no checkpoint: --resume refuses it, and so does the
            // same command without --force
            asked_cli = true;
            CHECK(run({program, "--resume", dir}, err) == 2);
            const std::string resume_message = read_file(err);
            CHECK(contains(resume_message, dir) && contains(resume_message, "no checkpoint.bin") &&
                  contains(resume_message, "before its first checkpoint") && contains(resume_message, "--force"));
            CHECK(run(fresh_run(program, dir, kSteps), err) == 2);
            const std::string fresh_message = read_file(err);
            CHECK(contains(fresh_message, dir) && contains(fresh_message, "before its first checkpoint: --force"));
            std::printf("  no checkpoint yet: --resume says \"%s\"\n  the same command says \"%s\"\n",
                        resume_message.substr(0, resume_message.size() - 1).c_str(),
                        fresh_message.substr(0, fresh_message.size() - 1).c_str());
        }
    }
    std::printf("%d kills (%d before the first checkpoint, %d while writing a checkpoint)\n", kills,
                kills_before_checkpoint, kills_in_write);
    CHECK(checkpoint_step(dir) == kSteps);
    check_same_run(full, dir);
}

// chmod every file in dir to file_mode and dir to dir_mode; with to_nobody, chown them all to
// 65534 first
void set_folder_access(const std::string& dir, mode_t dir_mode, mode_t file_mode, bool to_nobody) {
    DIR* d = opendir(dir.c_str());
    CHECK(d != nullptr);
    while (const dirent* e = readdir(d)) {
        if (std::strcmp(e->d_name, ".") == 0 || std::strcmp(e->d_name, "..") == 0) continue;
        const std::string path = dir + "/" + e->d_name;
        if (to_nobody) CHECK(chown(path.c_str(), kNobody, kNobody) == 0);
        CHECK(chmod(path.c_str(), file_mode) == 0);
    }
    closedir(d);
    if (to_nobody) CHECK(chown(dir.c_str(), kNobody, kNobody) == 0);
    CHECK(chmod(dir.c_str(), dir_mode) == 0);
}

// the path of bin/train an unprivileged child can run: program itself if it can, else a copy
// in tmp (a folder the child can reach)
std::string program_for_unprivileged(const std::string& program, const std::string& tmp) {
    if (geteuid() != 0) return program;
    const pid_t pid = fork();
    CHECK(pid >= 0);
    if (pid == 0) {
        become_unprivileged();
        _exit(access(program.c_str(), X_OK) == 0 ? 0 : 1);
    }
    int status = 0;
    CHECK(waitpid(pid, &status, 0) == pid && WIFEXITED(status));
    if (WEXITSTATUS(status) == 0) return program;
    const std::string copy = tmp + "/train";
    { std::ofstream(copy, std::ios::binary) << read_file(program); }
    CHECK(chmod(copy.c_str(), 0755) == 0);
    std::printf("uid %u cannot run %s: running a copy, %s\n", unsigned(kNobody), program.c_str(), copy.c_str());
    return copy;
}

// bin/train, run on the folder dir, exited with `code`: that must be expected_code, with a message
// naming dir/file and the cause; dir's checkpoint.bin is still `checkpoint`, no temporary file left
void check_refused(int code, int expected_code, const std::string& err, const std::string& dir,
                   const std::string& file, const std::string& cause, const std::string& checkpoint) {
    const std::string message = read_file(err);
    std::printf("  exit %d: %s", code, message.c_str());
    CHECK(code == expected_code);
    CHECK(contains(message, dir + "/" + file) && contains(message, cause));
    CHECK(read_file(dir + "/checkpoint.bin") == checkpoint);
    CHECK(!exists(dir + "/checkpoint.bin.tmp"));
}

}  // namespace

int main() {
    std::setvbuf(stdout, nullptr, _IOLBF, 0);   // the kill points in order with a failed CHECK's message
    char tmpl[] = "/tmp/hidi_crash_XXXXXX";
    CHECK(mkdtemp(tmpl) != nullptr);
    const std::string tmp = tmpl, err = tmp + "/stderr.txt";
    const std::string program = "bin/train";
    const std::string full = tmp + "/full", killed = tmp + "/killed";

    // the uninterrupted run, and its time for the kill delays
    const Outcome reference = wait_or_kill(spawn(fresh_run(program, full, kSteps), err, {}), nullptr);
    CHECK(reference.exit_code == 0);
    std::printf("uninterrupted run: %lld steps in %.0f ms\n", (long long)kSteps, reference.ms);

    // 1. repeated SIGKILL
    check_repeated_kills(program, full, reference.ms, killed, err);

    // a run stopped at step 2000 with its checkpoint; "ro" is a copy of it for 3.
    const std::string disk = tmp + "/disk", ro = tmp + "/ro";
    CHECK(run(fresh_run(program, disk, 2000), err) == 0);
    CHECK(std::system(("cp -a " + disk + " " + ro).c_str()) == 0);
    const std::string checkpoint_2000 = read_file(disk + "/checkpoint.bin");
    const Args resume_disk = {program, "--resume", disk, "--steps", std::to_string(kSteps)};

    // 2. full disk: no file may grow past half the step-2000 checkpoint, so the checkpoint at
    // the next episode end (2500) cannot be written; the CSV rows up to it can
    std::printf("full disk (files limited to %zu bytes):\n", checkpoint_2000.size() / 2);
    ChildLimits small_files;
    small_files.max_file_bytes = rlim_t(checkpoint_2000.size() / 2);
    check_refused(run(resume_disk, err, small_files), 1, err, disk, "checkpoint.bin", std::strerror(EFBIG),
                  checkpoint_2000);
    CHECK(contains(read_file(err), "is intact"));
    CHECK(contains(read_file(disk + "/eval.csv"), "\n2500,"));   // it ran up to that checkpoint
    CHECK(run(resume_disk, err) == 0);
    check_same_run(full, disk);

    // 3. an unwritable run folder, as an unprivileged user (root ignores permissions)
    const bool as_root = geteuid() == 0;
    CHECK(chmod(tmp.c_str(), 0755) == 0);   // mkdtemp's 0700 would keep uid 65534 out
    const std::string unprivileged_program = program_for_unprivileged(program, tmp);
    ChildLimits unprivileged;
    unprivileged.unprivileged = true;
    const Args resume_ro = {unprivileged_program, "--resume", ro, "--steps", std::to_string(kSteps)};
    // CSV files it cannot write: refused when resuming, before any training
    std::printf("read-only run folder and files%s:\n", as_root ? " (as uid 65534)" : "");
    set_folder_access(ro, 0555, 0444, as_root);
    check_refused(run(resume_ro, err, unprivileged), 2, err, ro, "eval.csv", std::strerror(EACCES), checkpoint_2000);
    // writable files in a read-only folder: it trains to the next checkpoint, which fails
    std::printf("read-only run folder%s:\n", as_root ? " (as uid 65534)" : "");
    set_folder_access(ro, 0555, 0644, false);
    check_refused(run(resume_ro, err, unprivileged), 1, err, ro, "checkpoint.bin", std::strerror(EACCES),
                  checkpoint_2000);
    CHECK(contains(read_file(err), "is intact"));
    // a fresh run cannot create its folder in there
    CHECK(run(fresh_run(unprivileged_program, ro + "/new", 1000), err, unprivileged) == 2);
    CHECK(contains(read_file(err), ro + "/new: cannot create the folder: " + std::strerror(EACCES)));
    // writable again: the run resumes to the uninterrupted run's results
    set_folder_access(ro, 0755, 0644, false);
    CHECK(run(resume_ro, err) == 0);
    check_same_run(full, ro);

    // --out under a regular file, or at one: exit 2 naming it, nothing created or changed
    const std::string plain = tmp + "/plain.txt";
    { std::ofstream(plain) << "not a folder\n"; }
    for (const std::string& out : {plain + "/run", plain}) {
        CHECK(run(fresh_run(program, out, 1000), err) == 2);
        const std::string message = read_file(err);
        std::printf("--out %s: %s", out.c_str(), message.c_str());
        CHECK(contains(message, plain + ": cannot create the folder: it exists and is not a folder"));
    }
    CHECK(read_file(plain) == "not a folder\n");

    CHECK(std::system(("rm -rf " + tmp).c_str()) == 0);
    std::printf("crash safety ok\n");
    return 0;
}
