// bin/envs from the repository root: listing, export and SVG succeed (exit 0) and their files are
// usable; bad input (unknown task, bad flag value, unreadable or invalid XML, unwritable path)
// prints a message and exits with code 2.
#include "env/physics.h"
#include "tests/check.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>

namespace {

std::string temp_path(const char* what) {
    return "/tmp/hidi_test_env_cli_" + std::to_string(getpid()) + "_" + what;
}

// exit status of bin/envs ARGS, its stderr captured in err
int run_envs(const std::string& args, std::string* err = nullptr) {
    const std::string err_path = temp_path("stderr");
    const std::string command = "bin/envs " + args + " > /dev/null 2> " + err_path;
    const int status = std::system(command.c_str());
    if (err) *err = read_text_file(err_path);
    std::remove(err_path.c_str());
    CHECK(WIFEXITED(status));
    return WEXITSTATUS(status);
}

void check_fails(const std::string& args, const std::string& message) {
    std::string err;
    const int code = run_envs(args, &err);
    if (code != 2 || err.find(message) == std::string::npos) {
        std::fprintf(stderr, "bin/envs %s: exit %d, stderr '%s' (wanted 2 and '%s')\n", args.c_str(), code, err.c_str(),
                     message.c_str());
        std::exit(1);
    }
}

}  // namespace

int main() {
    if (access("bin/envs", X_OK) != 0) {
        std::fprintf(stderr, "bin/envs is missing: build it (make bin/envs) and run this from the repository root\n");
        return 1;
    }
    // good input
    CHECK(run_envs("--help") == 0);
    CHECK(run_envs("--list") == 0);
    CHECK(run_envs("--env AntFall --stochastic 0.05 --image --info") == 0);

    const std::string xml = temp_path("model.xml"), svg = temp_path("map.svg"), bad = temp_path("bad.xml");
    CHECK(run_envs("--env AntPush --export-xml " + xml) == 0);
    {
        Physics p = Physics::from_file(xml);   // compiles on its own
        CHECK(p.model()->nu == 8 && p.body_id("block_2_2") > 0);
    }
    CHECK(run_envs("--env AntPush --xml " + xml + " --info") == 0);
    CHECK(run_envs("--env AntFourRooms --svg " + svg + " --rollout-steps 200 --seed 3") == 0);
    {
        const std::string text = read_text_file(svg);
        CHECK(text.compare(0, 4, "<svg") == 0 && text.find("</svg>") != std::string::npos);
        CHECK(text.find("<polyline") != std::string::npos && text.find("<rect") != std::string::npos);
    }

    // bad input
    check_fails("--env AntMazeX --info", "unknown task 'AntMazeX'");
    check_fails("--env AntMaze --reward medium", "dense, sparse or default");
    check_fails("--env AntMaze --stochastic abc", "--stochastic");
    check_fails("--env AntMaze --stochastic", "wants a value");
    check_fails("--env Reacher3D --image", "maze tasks only");
    check_fails("--env AntMaze --rollout-steps -4 --svg " + svg, "--rollout-steps");
    check_fails("--env AntMaze --frobnicate", "unknown argument '--frobnicate'");
    check_fails("", "usage");
    check_fails("--env AntMaze --xml /nonexistent/model.xml", "cannot read '/nonexistent/model.xml'");
    write_text_file(bad, "<mujoco><worldbody><body></mujoco>");
    check_fails("--env AntMaze --xml " + bad, "MuJoCo cannot compile");
    check_fails("--env AntMaze --export-xml /nonexistent/dir/model.xml", "cannot write");

    std::remove(xml.c_str());
    std::remove(svg.c_str());
    std::remove(bad.c_str());
    std::printf("test_env_cli: ok\n");
    return 0;
}
