// Kill-and-resume equals uninterrupted: a short PointMaze hiro run (small networks so the test
// is quick) is stopped by --steps and resumed, and killed with SIGKILL after its first
// checkpoint and resumed; both give the eval.csv of the uninterrupted run (wall_seconds aside)
// and the same train.csv rows (timing columns aside). The same for a stopped and resumed hidi
// run whose GP refits, EMA steps and evaluation selection all happen within the test, which also
// trains the same when it evaluates half as often, and a wider hidi run resumed with 2 threads
// equals its 1-thread twin. Also the run-folder refusals (a CSV with other columns among them)
// and --help.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

#include "tests/check.h"
#include "tests/run_files.h"

namespace {

const std::string kBase = "bin/train --method hiro --env PointMaze --seed 3 --low-hidden 32 --high-hidden 32 "
                          "--eval-every 500 --eval-episodes 2 --checkpoint-every 500 --log-every 500 ";
// hidi with small networks, a small GP refit every 500 steps and the EMA from update 20
const std::string kHidi = "bin/train --method hidi --env PointMaze --seed 5 --low-hidden 32 --high-hidden 32 "
                          "--diffusion-hidden 32 --gp-inducing 16 --gp-data 256 --gp-refit-every 500 "
                          "--ema-start 20 --eval-every 500 --eval-episodes 2 --checkpoint-every 500 "
                          "--log-every 500 ";

int run(const std::string& cmd) {
    const int status = std::system((cmd + " >/dev/null 2>&1").c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// the sum of a train.csv column over its rows
long column_sum(const std::string& csv, const std::string& name) {
    long sum = 0;
    for (const std::string& cell : csv_column(csv, name)) sum += std::stol(cell);
    return sum;
}

bool exists(const std::string& path) {
    struct stat st;
    return stat(path.c_str(), &st) == 0;
}

void check_same_run(const std::string& a, const std::string& b) {
    const std::string eval_a = without_last_columns(read_file(a + "/eval.csv"), 1);
    const std::string eval_b = without_last_columns(read_file(b + "/eval.csv"), 1);
    std::printf("eval rows of %s:\n%s", a.c_str(), eval_a.c_str());
    CHECK(eval_a.size() > 60);
    CHECK(eval_a == eval_b);
    CHECK(without_last_columns(read_file(a + "/train.csv"), 2) == without_last_columns(read_file(b + "/train.csv"), 2));
}

}  // namespace

int main() {
    char tmpl[] = "/tmp/hidi_resume_XXXXXX";
    CHECK(mkdtemp(tmpl) != nullptr);
    const std::string dir = tmpl;
    const std::string full = dir + "/full", stopped = dir + "/stopped", killed = dir + "/killed";

    CHECK(run(kBase + "--steps 3000 --out " + full) == 0);

    // stopped by its step budget at 1500, resumed to 3000
    CHECK(run(kBase + "--steps 1500 --out " + stopped) == 0);
    CHECK(run("bin/train --resume " + stopped + " --steps 3000") == 0);
    check_same_run(full, stopped);

    // killed at some point after its first checkpoint, resumed
    const pid_t pid = fork();
    CHECK(pid >= 0);
    if (pid == 0) {
        const std::string cmd = kBase + "--steps 3000 --out " + killed + " >/dev/null 2>&1";
        execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), (char*)nullptr);
        _exit(127);
    }
    while (!exists(killed + "/checkpoint.bin")) usleep(2000);
    usleep(300000);
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    CHECK(WIFSIGNALED(status) || (WIFEXITED(status) && WEXITSTATUS(status) == 0));
    CHECK(run("bin/train --resume " + killed) == 0);
    check_same_run(full, killed);

    // hidi: stopped at 1500 (after its first GP fit), resumed to 3000
    const std::string hidi_full = dir + "/hidi_full", hidi_stopped = dir + "/hidi_stopped";
    CHECK(run(kHidi + "--steps 3000 --out " + hidi_full) == 0);
    CHECK(run(kHidi + "--steps 1500 --out " + hidi_stopped) == 0);
    CHECK(run("bin/train --resume " + hidi_stopped + " --steps 3000") == 0);
    check_same_run(hidi_full, hidi_stopped);
    // resumed with 2 threads (networks wide enough that the products split over both): the
    // same rows, since every parallel loop splits work over outputs and never a sum
    std::string wide = kHidi;
    for (const char* flag : {"--low-hidden 32", "--high-hidden 32", "--diffusion-hidden 32"})
        wide.replace(wide.find(flag), std::string(flag).size(), std::string(flag).substr(0, std::string(flag).size() - 2) + "128");
    const std::string wide_full = dir + "/wide_full", wide_two_threads = dir + "/wide_two_threads";
    CHECK(run(wide + "--steps 2000 --out " + wide_full) == 0);
    CHECK(run(wide + "--steps 1000 --out " + wide_two_threads) == 0);
    CHECK(run("bin/train --resume " + wide_two_threads + " --steps 2000 --threads 2") == 0);
    check_same_run(wide_full, wide_two_threads);
    const std::string hidi_train = read_file(hidi_full + "/train.csv");
    CHECK(column_sum(hidi_train, "high_gp_fits") == 5);   // at 1000, 1500, ..., 3000
    CHECK(column_sum(hidi_train, "high_gp_fit_failures") == 0);
    // evaluations draw from streams of their own: evaluating half as often trains the same
    const std::string hidi_sparse_eval = dir + "/hidi_sparse_eval";
    std::string sparse = kHidi + "--steps 3000 --out " + hidi_sparse_eval;
    sparse.replace(sparse.find("--eval-every 500"), 16, "--eval-every 1000");
    CHECK(run(sparse) == 0);
    CHECK(without_last_columns(read_file(hidi_sparse_eval + "/train.csv"), 2) == without_last_columns(hidi_train, 2));

    // refusals: a folder holding a run, a resume that changes the config, a corrupt checkpoint
    CHECK(run(kBase + "--steps 1000 --out " + full) == 2);
    CHECK(run("bin/train --resume " + full + " --seed 4") == 2);
    CHECK(run("bin/train --resume " + dir + "/absent") == 2);
    {
        std::fstream f(stopped + "/checkpoint.bin", std::ios::in | std::ios::out | std::ios::binary);
        f.seekp(100);
        f.put('\x5a');
    }
    CHECK(run("bin/train --resume " + stopped + " --steps 4000") == 2);
    CHECK(run(kBase + "--steps 1000 --force --out " + stopped) == 0);
    // an eval.csv whose header names other columns (a longer one, so only the header tells):
    // refused, and no CSV is touched
    {
        std::string eval = read_file(killed + "/eval.csv");
        eval.insert(eval.find('\n'), ",another_column");
        std::ofstream(killed + "/eval.csv", std::ios::binary) << eval;
        const std::string train = read_file(killed + "/train.csv");
        CHECK(run("bin/train --resume " + killed + " --steps 4000") == 2);
        CHECK(read_file(killed + "/eval.csv") == eval && read_file(killed + "/train.csv") == train);
    }
    CHECK(run("bin/train --steps 0") == 2);
    CHECK(run("bin/train --no-such-flag 1") == 2);
    CHECK(run("bin/train --env NoSuchTask") == 2);
    // --help exits 0 and shows each section once
    const std::string help_path = dir + "/help.txt";
    CHECK(std::system(("bin/train --help > " + help_path + " 2>&1").c_str()) == 0);
    const std::string help = read_file(help_path);
    for (const char* section : {"usage: train", "options (default shown):", "task options:", "--high-warmup-steps"})
        CHECK(help.find(section) != std::string::npos && help.find(section) == help.rfind(section));

    CHECK(std::system(("rm -rf " + dir).c_str()) == 0);
    std::printf("resume ok\n");
    return 0;
}
