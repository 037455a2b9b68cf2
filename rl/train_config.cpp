#include "rl/train_config.h"

#include <fstream>
#include <functional>
#include <sstream>

#include "core/parse.h"

namespace {

struct Option {
    std::string key;
    std::string help;
    std::function<bool(TrainConfig&, const std::string&)> set;   // false: bad value
    std::function<std::string(const TrainConfig&)> get;
    std::string expects;   // what a good value looks like, for the error message
};

std::string format_double(double v) {
    std::ostringstream s;
    s.precision(17);
    s << v;
    // shortest form that reads back to the same double
    for (int p = 1; p <= 17; ++p) {
        std::ostringstream t;
        t.precision(p);
        t << v;
        if (std::stod(t.str()) == v) return t.str();
    }
    return s.str();
}

// field is a generic lambda returning a reference to the member, for const and non-const configs
template <class Field>
Option real(const std::string& key, double lo, double hi, Field field, const std::string& help) {
    Option o;
    o.key = key;
    o.help = help;
    o.expects = "a number in [" + format_double(lo) + ", " + format_double(hi) + "]";
    o.set = [field, lo, hi](TrainConfig& c, const std::string& v) {
        double x;
        if (!parse_double(v, &x) || x < lo || x > hi) return false;
        field(c) = x;
        return true;
    };
    o.get = [field](const TrainConfig& c) { return format_double(field(c)); };
    return o;
}

template <class Int, class Field>
Option integer(const std::string& key, int64_t lo, int64_t hi, Field field, const std::string& help) {
    Option o;
    o.key = key;
    o.help = help;
    o.expects = "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    o.set = [field, lo, hi](TrainConfig& c, const std::string& v) {
        int64_t x;
        if (!parse_int64(v, &x) || x < lo || x > hi) return false;
        field(c) = Int(x);
        return true;
    };
    o.get = [field](const TrainConfig& c) { return std::to_string(field(c)); };
    return o;
}

template <class Field>
Option flag(const std::string& key, Field field, const std::string& help) {
    Option o;
    o.key = key;
    o.help = help;
    o.expects = "0 or 1";
    o.set = [field](TrainConfig& c, const std::string& v) { return parse_bool(v, &field(c)); };
    o.get = [field](const TrainConfig& c) { return std::string(field(c) ? "1" : "0"); };
    return o;
}

// the options of one TD3 level, keys prefixed "low-" or "high-"
void add_level_options(std::vector<Option>& out, const std::string& level,
                       LevelConfig TrainConfig::*member, const std::string& who) {
    auto f = [member](auto field) {
        return [member, field](auto& c) -> auto& { return (c.*member).*field; };
    };
    const std::string p = level + "-";
    out.push_back(real(p + "actor-lr", 1e-8, 1, f(&LevelConfig::actor_lr), who + " actor Adam learning rate"));
    out.push_back(real(p + "critic-lr", 1e-8, 1, f(&LevelConfig::critic_lr), who + " critic Adam learning rate"));
    out.push_back(real(p + "critic-weight-decay", 0, 1, f(&LevelConfig::critic_weight_decay),
                       who + " critic L2 weight decay (added to the gradient)"));
    out.push_back(real(p + "gamma", 0, 1, f(&LevelConfig::gamma), who + " discount"));
    out.push_back(real(p + "tau", 0, 1, f(&LevelConfig::tau), who + " polyak rate of the targets"));
    out.push_back(real(p + "policy-noise", 0, 100, f(&LevelConfig::policy_noise),
                       who + " target smoothing noise sigma (absolute units)"));
    out.push_back(real(p + "noise-clip", 0, 100, f(&LevelConfig::noise_clip), who + " target smoothing noise clip"));
    out.push_back(real(p + "expl-noise", -1, 100, f(&LevelConfig::expl_noise),
                       who + " exploration noise sigma; -1: the task's default"));
    out.push_back(integer<int>(p + "hidden", 1, 4096, f(&LevelConfig::hidden), who + " hidden layer width (two layers)"));
    out.push_back(integer<int>(p + "batch", 1, 65536, f(&LevelConfig::batch), who + " batch size"));
    out.push_back(integer<int64_t>(p + "buffer", 1, int64_t(1) << 30, f(&LevelConfig::buffer),
                                   who + " replay buffer capacity"));
}

// the options of the HIDI high level (TrainConfig::hidi)
void add_hidi_options(std::vector<Option>& out) {
    auto f = [](auto field) { return [field](auto& c) -> auto& { return c.hidi.*field; }; };
    out.push_back(integer<int>("diffusion-steps", 1, 1000, f(&HidiConfig::diffusion_steps),
                               "N, steps of the diffusion chain"));
    out.push_back(integer<int>("diffusion-hidden", 1, 4096, f(&HidiConfig::diffusion_hidden),
                               "width of the denoiser trunk's three hidden layers"));
    out.push_back(real("diffusion-lr", 1e-8, 1, f(&HidiConfig::diffusion_lr), "diffusion actor Adam learning rate"));
    out.push_back(real("diffusion-grad-clip", 0, 1e6, f(&HidiConfig::diffusion_grad_clip),
                       "diffusion actor gradient norm clip; 0: none"));
    out.push_back(real("psi", 0, 1e6, f(&HidiConfig::psi), "weight of the GP prior loss L_gp"));
    out.push_back(real("eta", 0, 1e6, f(&HidiConfig::eta), "weight of the critic loss L_dpg of the diffusion actor"));
    out.push_back(real("epsilon", 0, 1, f(&HidiConfig::epsilon),
                       "probability of the GP mean (hidi, hiro-gp) or a uniform subgoal (hidi-eps) at a decision"));
    out.push_back(real("ema-decay", 0, 1, f(&HidiConfig::ema_decay),
                       "decay of the EMA actor that gives the critic's target subgoals"));
    out.push_back(integer<int>("ema-every", 1, 1 << 30, f(&HidiConfig::ema_every),
                               "an EMA step every this many actor updates"));
    out.push_back(integer<int64_t>("ema-start", 0, int64_t(1) << 40, f(&HidiConfig::ema_start),
                                   "no EMA step before this actor update"));
    out.push_back(integer<int>("gp-inducing", 1, 4096, f(&HidiConfig::gp_inducing), "M, inducing inputs of the sparse GP"));
    out.push_back(integer<int>("gp-data", 1, 1 << 20, f(&HidiConfig::gp_data),
                               "the GP fits on this many most recent relabeled pairs (at least gp-inducing)"));
    out.push_back(integer<int64_t>("gp-refit-every", 1, int64_t(1) << 40, f(&HidiConfig::gp_refit_every),
                                   "env steps between GP fits"));
    out.push_back(flag("gp-ard", f(&HidiConfig::gp_ard), "one GP lengthscale per input (0: one shared)"));
    out.push_back(integer<int>("gp-adam-steps", 0, 100000, f(&HidiConfig::gp_adam_steps),
                               "Adam steps on the GP's bound per fit"));
    out.push_back(real("gp-lr", 1e-8, 10, f(&HidiConfig::gp_lr), "learning rate of those steps"));
    out.push_back(flag("eval-selection", f(&HidiConfig::eval_selection),
                       "the subgoal selection rule also at evaluation (0: always the actor's subgoal)"));
}

const std::vector<Option>& options() {
    static const std::vector<Option> table = [] {
        std::vector<Option> t;
        Option method;
        method.key = "method";
        method.help = "high-level method";
        method.expects = "one of";
        for (const std::string& m : method_names()) method.expects += " " + m;
        method.set = [](TrainConfig& c, const std::string& v) {
            for (const std::string& m : method_names())
                if (m == v) return c.method = v, true;
            return false;
        };
        method.get = [](const TrainConfig& c) { return c.method; };
        t.push_back(method);
        Option seed;
        seed.key = "seed";
        seed.help = "random seed (networks, exploration, tasks)";
        seed.expects = "a non-negative integer";
        seed.set = [](TrainConfig& c, const std::string& v) { return parse_uint64(v, &c.seed); };
        seed.get = [](const TrainConfig& c) { return std::to_string(c.seed); };
        t.push_back(seed);
        t.push_back(integer<int64_t>("steps", 1, int64_t(1) << 40, [](auto& c) -> auto& { return c.steps; },
                                     "environment steps to train for"));
        t.push_back(integer<int64_t>("eval-every", 1, int64_t(1) << 40,
                                     [](auto& c) -> auto& { return c.eval_every; },
                                     "evaluate every this many env steps"));
        t.push_back(integer<int>("eval-episodes", 1, 100000, [](auto& c) -> auto& { return c.eval_episodes; },
                                 "episodes per evaluation (on the task's evaluation goal)"));
        t.push_back(integer<int64_t>("checkpoint-every", 1, int64_t(1) << 40,
                                     [](auto& c) -> auto& { return c.checkpoint_every; },
                                     "write a checkpoint every this many env steps (at the next episode end)"));
        t.push_back(integer<int64_t>("log-every", 1, int64_t(1) << 40,
                                     [](auto& c) -> auto& { return c.log_every; },
                                     "a train.csv row every this many env steps"));
        t.push_back(integer<int>("threads", 1, 256, [](auto& c) -> auto& { return c.threads; },
                                 "OpenMP threads"));
        Option precision;
        precision.key = "matmul-precision";
        precision.help = "highest: float32 products; high: bf16x3 products on AMX where the CPU has it "
                         "(16 of each operand's 24 bits; faster)";
        precision.expects = "highest or high";
        precision.set = [](TrainConfig& c, const std::string& v) {
            return (v == "highest" || v == "high") && (c.matmul_precision = v, true);
        };
        precision.get = [](const TrainConfig& c) { return c.matmul_precision; };
        t.push_back(precision);
        Option out;
        out.key = "out";
        out.help = "run folder (default runs/<env>-<method>-seed<seed>)";
        out.expects = "a path";
        out.set = [](TrainConfig& c, const std::string& v) { return !v.empty() && (c.out = v, true); };
        out.get = [](const TrainConfig& c) { return run_folder(c); };
        t.push_back(out);
        add_level_options(t, "low", &TrainConfig::low, "controller");
        add_level_options(t, "high", &TrainConfig::high, "manager");
        t.push_back(integer<int>("manager-period", 0, 1000, [](auto& c) -> auto& { return c.manager_period; },
                                 "c, steps between high-level decisions; 0: the task's"));
        t.push_back(real("subgoal-bound-scale", 1e-3, 1e3, [](auto& c) -> auto& { return c.subgoal_bound_scale; },
                         "multiplies the task's subgoal bounds"));
        t.push_back(real("high-reward-scale", 0, 1e6, [](auto& c) -> auto& { return c.high_reward_scale; },
                         "manager reward = this x sum of env rewards over c steps"));
        t.push_back(real("intrinsic-scale", 0, 1e6, [](auto& c) -> auto& { return c.intrinsic_scale; },
                         "scale of the controller's intrinsic reward"));
        t.push_back(flag("inner-dones", [](auto& c) -> auto& { return c.inner_dones; },
                         "controller transitions end (done) at every subgoal period, not only at episode ends"));
        t.push_back(flag("correction", [](auto& c) -> auto& { return c.correction; },
                         "HIRO off-policy correction of stored subgoals"));
        t.push_back(integer<int>("correction-draws", 0, 1000, [](auto& c) -> auto& { return c.correction_draws; },
                                 "Gaussian candidates of the correction (besides the stored and the achieved)"));
        t.push_back(real("correction-sigma", 0, 100, [](auto& c) -> auto& { return c.correction_sigma; },
                         "sigma of the correction's draws, as a fraction of the subgoal bound"));
        t.push_back(integer<int64_t>("low-iterations", 0, int64_t(1) << 30,
                                     [](auto& c) -> auto& { return c.low_iterations; },
                                     "controller updates at each episode end; 0: the episode's steps"));
        t.push_back(integer<int64_t>("high-iterations", 0, int64_t(1) << 30,
                                     [](auto& c) -> auto& { return c.high_iterations; },
                                     "manager updates at each episode end; 0: ceil(episode steps / 10)"));
        t.push_back(integer<int64_t>("high-warmup-steps", 0, int64_t(1) << 40,
                                     [](auto& c) -> auto& { return c.high_warmup_steps; },
                                     "before this env step: uniform subgoals, no manager updates; 0: none"));
        add_hidi_options(t);
        return t;
    }();
    return table;
}

const Option* find_option(const std::string& key) {
    for (const Option& o : options())
        if (o.key == key) return &o;
    return nullptr;
}

}  // namespace

const std::vector<std::string>& method_names() {
    static const std::vector<std::string> names = {"hidi", "hidi-a", "hidi-b", "hidi-eps", "hiro-gp", "hiro"};
    return names;
}

bool find_train_option(const std::string& key, bool* takes_value) {
    const std::string k = strip_option_dashes(key);
    if (find_option(k)) {
        *takes_value = true;
        return true;
    }
    return is_task_flag(k, takes_value);
}

bool set_train_option(TrainConfig& config, const std::string& key, const std::string& value,
                      std::string* error) {
    const std::string k = strip_option_dashes(key);
    if (const Option* o = find_option(k)) {
        if (o->set(config, value)) return true;
        *error = "--" + k + " wants " + o->expects + ", got '" + value + "'";
        return false;
    }
    bool takes_value;
    if (is_task_flag(k, &takes_value)) return parse_task_flag(config.task, k, value, error);
    *error = "unknown option '" + key + "' (see --help)";
    return false;
}

bool parse_train_config_text(const std::string& text, const std::string& source,
                             TrainConfig& config, std::string* error) {
    std::istringstream in(text);
    std::string line;
    for (int number = 1; std::getline(in, line); ++number) {
        const size_t hash = line.find('#');
        if (hash != std::string::npos) line.erase(hash);
        const auto trim = [](std::string s) {
            const size_t b = s.find_first_not_of(" \t\r");
            const size_t e = s.find_last_not_of(" \t\r");
            return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
        };
        line = trim(line);
        if (line.empty()) continue;
        const size_t eq = line.find('=');
        const std::string where = source + ":" + std::to_string(number) + ": ";
        if (eq == std::string::npos) {
            *error = where + "expected 'key = value', got '" + line + "'";
            return false;
        }
        std::string message;
        if (!set_train_option(config, trim(line.substr(0, eq)), trim(line.substr(eq + 1)), &message)) {
            *error = where + message;
            return false;
        }
    }
    return true;
}

bool read_train_config_file(const std::string& path, TrainConfig& config, std::string* error) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        *error = path + ": cannot open the config file";
        return false;
    }
    std::ostringstream text;
    text << in.rdbuf();
    return parse_train_config_text(text.str(), path, config, error);
}

std::string train_config_text(const TrainConfig& config) {
    std::string text;
    for (const auto& [key, value] : task_config_entries(config.task)) text += key + " = " + value + "\n";
    for (const Option& o : options()) text += o.key + " = " + o.get(config) + "\n";
    return text;
}

std::string train_options_help() {
    const TrainConfig defaults;
    std::string text;
    for (const Option& o : options()) {
        std::string left = "  --" + o.key + " " + o.get(defaults);
        if (left.size() < 34) left.resize(34, ' ');
        else left += "\n" + std::string(34, ' ');
        text += left + o.help + "\n";
    }
    return text;
}

std::string run_folder(const TrainConfig& config) {
    if (!config.out.empty()) return config.out;
    return "runs/" + config.task.name + "-" + config.method + "-seed" + std::to_string(config.seed);
}
