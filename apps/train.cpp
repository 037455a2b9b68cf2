// bin/train: trains the two-level agent on a task and writes a run folder.
//   bin/train [--env NAME] [--method hiro] [--seed N] [--steps N] [--out DIR] [options...]
//   bin/train --config FILE [options...]      key = value lines, flags after it override
//   bin/train --resume DIR [--steps N] [--threads N]
//   bin/train --resume DIR --export-policy FILE   the checkpoint's policy to FILE, then exit
// Every run ends by writing DIR/policy.bin (diffusion/policy.h), and FILE too when given.
// See --help for every option with its default. Bad input: a message and exit code 2.
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <unistd.h>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "core/files.h"
#include "core/gemm.h"
#include "env/task.h"
#include "rl/policy_export.h"
#include "rl/progress_bar.h"
#include "rl/train_config.h"
#include "rl/trainer.h"

namespace {

struct BadInput : std::runtime_error {
    using std::runtime_error::runtime_error;
};

void print_help() {
    std::printf(
        "usage: train [options]\n"
        "Trains a two-level agent (HIRO framework) on a MuJoCo task; results go to a run folder\n"
        "(config.txt, eval.csv, train.csv, checkpoint.bin).\n\n"
        "  --config FILE                   read 'key = value' lines (flags after it override)\n"
        "  --resume DIR                    continue the run in DIR from its checkpoint\n"
        "                                  (only --steps and --threads may change)\n"
        "  --force                         replace a run folder that already holds a run\n"
        "  --export-policy FILE            also write the embeddable policy to FILE at the end\n"
        "                                  (with --resume: export the checkpoint's, then exit);\n"
        "                                  every run ends by writing DIR/policy.bin\n"
        "  --list-envs                     list the tasks and exit\n"
        "  --help                          this text\n\n"
        "options (default shown):\n%s\n%s",
        train_options_help().c_str(), task_flags_help());
}

void list_envs() {
    std::printf("%-14s %4s %4s %4s %4s %8s\n", "task", "obs", "act", "goal", "c", "episode");
    for (const std::string& name : task_names()) {
        TaskConfig cfg;
        cfg.name = name;
        const auto task = make_task(cfg);
        const TaskInfo& i = task->info();
        std::printf("%-14s %4d %4d %4d %4d %8d  %s\n", name.c_str(), i.obs_dim, i.action_dim, i.goal_dim,
                    i.manager_period, i.episode_length, i.description.c_str());
    }
    std::printf("(bin/envs --list shows bounds as well)\n");
}

}  // namespace

int main(int argc, char** argv) {
    TrainConfig config;
    std::string resume_dir, export_path;
    bool force = false;
    try {
        // options in order; --config applies where it stands
        std::vector<std::pair<std::string, std::string>> overrides;
        for (int i = 1; i < argc; ++i) {
            std::string arg = argv[i];
            if (arg == "--help" || arg == "-h") {
                print_help();
                return 0;
            }
            if (arg == "--list-envs") {
                list_envs();
                return 0;
            }
            if (arg == "--force") {
                force = true;
                continue;
            }
            if (arg.rfind("--", 0) != 0) throw BadInput("unexpected argument '" + arg + "' (see --help)");
            std::string key = arg.substr(2), value;
            const size_t eq = key.find('=');
            bool has_value = eq != std::string::npos;
            if (has_value) value = key.substr(eq + 1), key = key.substr(0, eq);
            bool takes_value = true;
            const bool special = key == "config" || key == "resume" || key == "export-policy";
            if (!special && !find_train_option(key, &takes_value))
                throw BadInput("unknown option '--" + key + "' (see --help)");
            if (!has_value) {
                if (takes_value) {
                    if (i + 1 >= argc) throw BadInput("--" + key + " needs a value");
                    value = argv[++i];
                } else {
                    value = "1";
                }
            }
            std::string error;
            if (key == "config") {
                if (!read_train_config_file(value, config, &error)) throw BadInput(error);
            } else if (key == "resume") {
                resume_dir = value;
            } else if (key == "export-policy") {
                export_path = value;
            } else {
                if (!set_train_option(config, key, value, &error)) throw BadInput(error);
                overrides.emplace_back(key, value);
            }
        }
        if (!resume_dir.empty()) {
            // the run's own config, with at most the step budget and threads changed
            TrainConfig saved;
            std::string error;
            if (!path_exists(resume_dir + "/checkpoint.bin"))
                throw BadInput(resume_dir + ": no checkpoint.bin to resume from" +
                               (path_exists(resume_dir + "/config.txt")
                                    ? " (the run stopped before its first checkpoint: the same command with --force "
                                      "starts it again)"
                                    : ""));
            std::string text;
            if (!read_file(resume_dir + "/config.txt", &text, &error) ||
                !parse_train_config_text(text, resume_dir + "/config.txt", saved, &error))
                throw BadInput(error);
            for (const auto& [key, value] : overrides) {
                if (key != "steps" && key != "threads")
                    throw BadInput("--" + key + " cannot change on --resume (only --steps and --threads)");
                if (!set_train_option(saved, key, value, &error)) throw BadInput(error);
            }
            config = saved;
            config.out = resume_dir;
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "train: %s\n", e.what());
        return 2;
    }

    const std::string folder = run_folder(config);
    std::unique_ptr<Trainer> trainer;
    try {
        trainer = std::make_unique<Trainer>(config);
        if (resume_dir.empty()) {
            if (path_exists(folder + "/config.txt") || path_exists(folder + "/checkpoint.bin")) {
                if (!force && !path_exists(folder + "/checkpoint.bin"))
                    throw BadInput(folder + " holds a run stopped before its first checkpoint: --force starts it again");
                if (!force)
                    throw BadInput(folder + " holds a run already: --resume " + folder +
                                   " continues it, --force replaces it");
                for (const char* f : {"checkpoint.bin", "eval.csv", "train.csv", "config.txt"})
                    std::remove((folder + "/" + f).c_str());
            }
            std::string error;
            if (!make_dirs(folder, &error) || !write_file_atomic(folder + "/config.txt", train_config_text(config), &error))
                throw BadInput(error);
            trainer->start(folder);
        } else {
            trainer->resume(folder);
            if (!export_path.empty()) {
                std::string error;
                if (!export_policy(*trainer, export_path, &error)) throw BadInput(error);
                std::printf("train: policy of %s (step %lld) written to %s\n", folder.c_str(),
                            (long long)trainer->steps_done(), export_path.c_str());
                return 0;
            }
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "train: %s\n", e.what());
        return 2;
    }
#ifdef _OPENMP
    omp_set_num_threads(config.threads);
#endif
    if (config.matmul_precision == "high" && !gemm_force_kernel("amx_bf16x3"))
        std::fprintf(stderr, "train: --matmul-precision high needs AMX (and Linux's permission for it); "
                             "this machine has none, so the products stay float32 (%s)\n", gemm_kernel_name());

    std::printf("train: %s on %s, seed %llu, %lld steps%s; results in %s/\n", config.method.c_str(),
                config.task.name.c_str(), (unsigned long long)config.seed, (long long)config.steps,
                resume_dir.empty() ? "" : " (resumed)", folder.c_str());
    std::fflush(stdout);
    try {
        ProgressBar bar(config.steps, trainer->steps_done());
        int64_t evals_seen = 0;
        trainer->run([&](const TrainProgress& p) {
            char status[96] = "";
            if (p.has_eval) std::snprintf(status, sizeof status, "success %.2f", p.last_eval.success_rate);
            bar.update(p.step, status);
            if (p.has_eval && p.step / config.eval_every != evals_seen) {
                evals_seen = p.step / config.eval_every;
                if (!bar.enabled()) {
                    std::printf("step %lld: success %.2f, final distance %.2f, %.0f steps/s\n", (long long)p.step,
                                p.last_eval.success_rate, p.last_eval.mean_final_distance, bar.rate(p.step));
                    std::fflush(stdout);
                }
            }
        });
        bar.finish();
        std::string error;
        for (const std::string& path : {folder + "/policy.bin", export_path})
            if (!path.empty() && !export_policy(*trainer, path, &error)) throw std::runtime_error(error);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "\ntrain: %s (the last checkpoint in %s is intact)\n", e.what(), folder.c_str());
        return 1;
    }
    std::printf("train: done, %lld steps; eval.csv, checkpoint.bin and policy.bin in %s/\n", (long long)config.steps, folder.c_str());
    return 0;
}
