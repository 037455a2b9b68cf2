// bin/waypoints from the repository root, on the policy of a short PointMaze run: it leads the
// controller for the asked episodes (one line each, a summary, an SVG with the planned path and
// every trajectory); bad input (no policy, a policy for another task, a task without x,y subgoals,
// a truncated policy file, bad values, unknown flags) prints a message and exits with code 2.
#include "env/physics.h"
#include "tests/check.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

namespace {

std::string temp_path(const char* what) {
    return "/tmp/hidi_test_waypoints_" + std::to_string(getpid()) + "_" + what;
}

// exit status of COMMAND, its stdout and stderr captured
int run(const std::string& command, std::string* out, std::string* err) {
    const std::string out_path = temp_path("stdout"), err_path = temp_path("stderr");
    const int status = std::system((command + " > " + out_path + " 2> " + err_path).c_str());
    *out = read_text_file(out_path);
    *err = read_text_file(err_path);
    std::remove(out_path.c_str());
    std::remove(err_path.c_str());
    CHECK(WIFEXITED(status));
    return WEXITSTATUS(status);
}

int count(const std::string& text, const std::string& what) {
    int n = 0;
    for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
}

void check_fails(const std::string& args, const std::string& message) {
    std::string out, err;
    const int code = run("bin/waypoints " + args, &out, &err);
    if (code != 2 || err.find(message) == std::string::npos) {
        std::fprintf(stderr, "bin/waypoints %s: exit %d, stderr '%s' (wanted 2 and '%s')\n", args.c_str(), code,
                     err.c_str(), message.c_str());
        std::exit(1);
    }
}

}  // namespace

int main() {
    if (access("bin/waypoints", X_OK) != 0 || access("bin/train", X_OK) != 0) {
        std::fprintf(stderr, "bin/waypoints or bin/train is missing: build them (make) and run this from the repository root\n");
        return 1;
    }
    const std::string dir = temp_path("run"), svg = temp_path("map.svg"), cut = temp_path("cut.bin");
    std::string out, err;
    // one episode of training writes DIR/policy.bin
    CHECK(run("bin/train --env PointMaze --method hiro --steps 500 --eval-every 500 --eval-episodes 1 --force --out " +
                  dir, &out, &err) == 0);
    const std::string policy = dir + "/policy.bin";

    CHECK(run("bin/waypoints --help", &out, &err) == 0 && out.find("usage: waypoints") == 0);
    CHECK(run("bin/waypoints --policy " + policy + " --env PointMaze --episodes 3 --seed 4 --svg " + svg, &out, &err) == 0);
    CHECK(count(out, "episode ") == 3 && out.find("success ") != std::string::npos);
    CHECK(out.find("led along a 20.") != std::string::npos);   // the U maze's path round the inner wall
    const std::string picture = read_text_file(svg);
    CHECK(picture.compare(0, 4, "<svg") == 0 && count(picture, "<polyline") == 4);

    // bad input
    check_fails("--env PointMaze", "--policy FILE is required");
    check_fails("--policy " + policy, "--env NAME is required");
    check_fails("--policy " + policy + " --env AntMaze", "a policy for observation 7");
    check_fails("--policy " + policy + " --env Reacher3D", "no x,y subgoals");
    check_fails("--policy " + policy + " --env PointMaze --ahead 0", "--ahead wants a positive number");
    check_fails("--policy " + policy + " --env PointMaze --episodes x", "--episodes wants");
    check_fails("--policy " + policy + " --env PointMaze --clearance 3", "no free path");
    check_fails("--policy " + policy + " --env PointMaze --bogus", "unknown argument '--bogus'");
    check_fails("--policy /nonexistent/policy.bin --env PointMaze", "/nonexistent/policy.bin");
    {
        const std::string bytes = read_text_file(policy);
        std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    }
    check_fails("--policy " + cut + " --env PointMaze", cut + ": ");

    std::system(("rm -rf " + dir + " " + svg + " " + cut).c_str());
    std::printf("waypoints: 3 led episodes with their picture; 10 bad inputs exit 2 with a message\n");
    return 0;
}
