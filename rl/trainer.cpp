#include "rl/trainer.h"

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <sys/stat.h>
#include <unistd.h>
#include <utility>

#include "core/clock.h"
#include "core/float_env.h"
#include "core/tensor_file.h"
#include "rl/hidi_manager.h"
#include "rl/hiro_manager.h"
#include "rl/numeric_fault.h"

namespace {

// 4: the actor loss's terms in trainer/sums; 5: the acting ones; 6: the decisions' saturation;
// 7: eval.csv's subgoal columns. A resume also compares each CSV's header with this build's, so
// a change of columns alone needs no new format.
constexpr int64_t kCheckpointFormat = 7;

// the CSV files of a run folder, in the order of the Trainer's csv_ array
struct CsvSpec {
    const char* name;
    const char* header;
};
constexpr CsvSpec kCsv[Trainer::kCsvCount] = {
    {"eval.csv",
     "step,success_rate,mean_return,mean_final_distance,reachability,subgoal_length,subgoal_saturated,wall_seconds"},
    {"train.csv",
     "step,episodes,low_critic_loss,low_actor_loss,low_mean_q,high_critic_loss,high_actor_loss,"
     "high_mean_q,high_relabeled_changed,high_gp_fits,high_gp_fit_failures,high_dm_loss,high_gp_loss,"
     "high_dpg_loss,high_dm_grad_norm,high_policy_grad_norm,high_saturated,low_saturated,low_step_distance,"
     "steps_per_s,wall_seconds"},
    {"timing.csv", "step,high_decisions,high_decision_seconds"},
    {"eval_trace.csv", "eval_step,t,achieved_x,achieved_y,subgoal_x,subgoal_y"},
};

double norm_diff(const float* a, const float* b, int n) {
    double s = 0;
    for (int i = 0; i < n; ++i) {
        const double d = double(a[i]) - b[i];
        s += d * d;
    }
    return std::sqrt(s);
}

double norm(const float* v, int n) {
    double s = 0;
    for (int i = 0; i < n; ++i) s += double(v[i]) * v[i];
    return std::sqrt(s);
}

// how many of v's n components are within 1% of their bound (|v_i| >= 0.99 bound_i)
int components_at_bound(const float* v, const std::vector<float>& bound, int n) {
    int count = 0;
    for (int i = 0; i < n; ++i) count += std::fabs(v[i]) >= 0.99f * bound[size_t(i)];
    return count;
}

FILE* open_csv(const std::string& path, const char* mode) {
    FILE* f = std::fopen(path.c_str(), mode);
    if (!f) throw std::runtime_error(path + ": cannot open for writing: " + std::strerror(errno));
    return f;
}

// the first line of a file without its newline, empty if absent or unreadable
std::string first_line(const std::string& path) {
    std::ifstream in(path);
    std::string line;
    std::getline(in, line);
    return line;
}

// the byte length of a file, -1 if absent
int64_t file_size(const std::string& path) {
    struct stat st;
    return stat(path.c_str(), &st) == 0 ? int64_t(st.st_size) : -1;
}

}  // namespace

uint64_t eval_episode_seed(uint64_t run_seed, int64_t index, int episode) {
    Rng r(run_seed ^ 0x6576616c5f736565ULL, uint64_t(index) * 100003ULL + uint64_t(episode));
    return r.next_u64();
}

std::unique_ptr<HighLevel> make_high_level(const HrlShape& shape, const TrainConfig& config,
                                           const Td3& controller, Rng* rng) {
    if (config.method == "hiro") return std::make_unique<HiroManager>(shape, config, controller, rng);
    HidiVariant variant;
    if (hidi_variant(config.method, &variant)) return std::make_unique<HidiManager>(shape, config, controller, rng);
    throw std::runtime_error("unknown method '" + config.method + "'");
}

Trainer::Trainer(const TrainConfig& config)
    : config_(config),
      task_(make_task(config.task)),
      eval_task_(make_task(config.task)),
      shape_(make_hrl_shape(*task_, config)),
      rng_(config.seed) {
    // weight decay and dead units drive weights and Adam moments subnormal, and subnormal
    // arithmetic is 10-100x slower: the training thread flushes them to zero (core/float_env.h)
    set_flush_denormals(true);
    // networks: controller first, then the manager, from one stream split off the run's seed
    Rng init = rng_.split();
    controller_ = std::make_unique<Controller>(shape_, config.low, config.intrinsic_scale, &init);
    manager_ = make_high_level(shape_, config, controller_->td3(), &init);
    low_buffer_ = std::make_unique<LowReplayBuffer>(int(config.low.buffer), shape_.state_dim,
                                                    shape_.subgoal_dim, shape_.action_dim);
    high_buffer_ = std::make_unique<HighReplayBuffer>(int(config.high.buffer), shape_.state_dim,
                                                      shape_.goal_dim, shape_.subgoal_dim,
                                                      shape_.action_dim, shape_.c);
    const size_t S = size_t(shape_.state_dim), G = size_t(shape_.subgoal_dim), A = size_t(shape_.action_dim);
    obs_.resize(S), obs2_.resize(S), ag_.resize(G), ag2_.resize(G);
    subgoal_.resize(G), next_subgoal_.resize(G), action_.resize(A);
    low_in_.resize(S), low_in2_.resize(S), high_in_.resize(size_t(shape_.high_input_dim()));
    seg_states_.resize(size_t(shape_.c) * S), seg_actions_.resize(size_t(shape_.c) * A);
    seg_start_.resize(S), seg_subgoal_.resize(G);
    next_eval_ = config.eval_every;
    next_checkpoint_ = config.checkpoint_every;
    next_log_ = config.log_every;
    progress_.total = config.steps;
}

Trainer::~Trainer() {
    for (FILE* f : csv_)
        if (f) std::fclose(f);
}

double Trainer::wall_seconds() const { return wall_before_ + (now_seconds() - t_start_); }

void Trainer::start(const std::string& folder) {
    folder_ = folder;
    t_start_ = now_seconds();
    for (int i = 0; i < kCsvCount; ++i) {
        csv_[i] = open_csv(folder + "/" + kCsv[i].name, "w");
        std::fprintf(csv_[i], "%s\n", kCsv[i].header);
        std::fflush(csv_[i]);
    }
    log_start_wall_ = 0;
}

void Trainer::resume(const std::string& folder) {
    folder_ = folder;
    const std::string path = folder + "/checkpoint.bin";
    TensorFile f;
    std::string error;
    if (!f.load(path, &error)) throw std::runtime_error(error);
    const auto fail = [&](const std::string& what) { throw std::runtime_error(path + ": " + what); };
    if (!all_finite(f.entries(), &error)) fail("entry " + error);
    int64_t format = 0;
    if (!f.read_i64("meta/format", &format, {1}, &error)) fail(error);
    if (format != kCheckpointFormat)
        fail("checkpoint format " + std::to_string(format) + " is not supported (this build reads format " +
             std::to_string(kCheckpointFormat) + "; resume it with the bin/train that wrote it)");
    const TensorEntry* cfg = f.find("meta/config");
    if (!cfg) fail("no meta/config entry");
    TrainConfig saved;
    if (!parse_train_config_text(std::string(cfg->bytes.begin(), cfg->bytes.end()), path, saved, &error)) fail(error);
    // everything but the step budget, the thread count and the folder must match the checkpoint
    saved.steps = config_.steps;
    saved.threads = config_.threads;
    saved.out = config_.out;   // a run folder may be moved or copied
    if (train_config_text(saved) != train_config_text(config_))
        fail("was written by a different configuration than " + folder + "/config.txt");
    int64_t counters[13];
    if (!f.read_i64("trainer/counters", counters, {13}, &error)) fail(error);
    for (int64_t c : counters)
        if (c < 0 || c > (int64_t(1) << 50)) fail("trainer/counters holds an impossible value");
    for (int i = 7; i < 12; ++i)
        if (counters[i] > INT32_MAX) fail("trainer/counters holds an impossible value");
    total_steps_ = counters[0], episodes_ = counters[1], evals_done_ = counters[2];
    next_eval_ = counters[3], next_checkpoint_ = counters[4], next_log_ = counters[5];
    log_start_step_ = counters[6];
    high_sum_.relabeled_changed = int(counters[7]);
    low_sum_.iterations = int(counters[8]);
    high_sum_.iterations = int(counters[9]);
    high_sum_.gp_fits = int(counters[10]), high_sum_.gp_fit_failures = int(counters[11]);
    high_decisions_ = counters[12];
    double sums[18];
    if (!f.read_f64("trainer/sums", sums, {18}, &error)) fail(error);
    wall_before_ = sums[0], log_start_wall_ = sums[1];
    low_sum_.critic_loss = sums[2], low_sum_.actor_loss = sums[3], low_sum_.mean_q = sums[4];
    high_sum_.critic_loss = sums[5], high_sum_.actor_loss = sums[6], high_sum_.mean_q = sums[7];
    high_decision_seconds_ = sums[8];
    high_sum_.actor_dm = sums[9], high_sum_.actor_gp = sums[10], high_sum_.actor_dpg = sums[11];
    high_sum_.dm_grad_norm = sums[12], high_sum_.policy_grad_norm = sums[13];
    saturated_actions_ = sums[14], step_distance_ = sums[15];
    saturated_subgoals_ = sums[16], window_decisions_ = sums[17];
    RngState st;
    if (!f.read_bytes("trainer/rng", &st, sizeof st, &error)) fail(error);
    if (!rng_state_valid(st)) fail("trainer/rng is not a valid random stream state");
    rng_.set_state(st);
    int64_t csv_bytes[kCsvCount];
    if (!f.read_i64("trainer/csv_bytes", csv_bytes, {uint64_t(kCsvCount)}, &error)) fail(error);
    if (!controller_->td3().load(f, "low", &error) || !manager_->load(f, "high", &error) ||
        !low_buffer_->load(f, "replay/low", &error) || !high_buffer_->load(f, "replay/high", &error))
        fail(error);
    for (int i = 0; i < kCsvCount; ++i) {
        const std::string csv = folder + "/" + kCsv[i].name;
        if (file_size(csv) < csv_bytes[i]) fail(csv + " is shorter than when the checkpoint was written");
        if (first_line(csv) != kCsv[i].header)
            fail(csv + " has other columns than this build writes (resume it with the bin/train that wrote it)");
    }
    // drop CSV rows written after the checkpoint, then append
    for (int i = 0; i < kCsvCount; ++i) {
        const std::string csv = folder + "/" + kCsv[i].name;
        if (truncate(csv.c_str(), csv_bytes[i]) != 0)
            throw std::runtime_error(csv + ": cannot truncate to the checkpoint's rows: " + std::strerror(errno));
        csv_[i] = open_csv(csv, "a");
    }
    t_start_ = now_seconds();
}

void Trainer::save_checkpoint() {
    TensorFileWriter w;
    const int64_t format = kCheckpointFormat;
    w.add_i64("meta/format", &format, {1});
    const std::string cfg = train_config_text(config_);
    w.add_bytes("meta/config", cfg.data(), cfg.size());
    const int64_t counters[13] = {total_steps_,
                                  episodes_,
                                  evals_done_,
                                  next_eval_,
                                  next_checkpoint_,
                                  next_log_,
                                  log_start_step_,
                                  high_sum_.relabeled_changed,
                                  low_sum_.iterations,
                                  high_sum_.iterations,
                                  high_sum_.gp_fits,
                                  high_sum_.gp_fit_failures,
                                  high_decisions_};
    w.add_i64("trainer/counters", counters, {13});
    const double sums[18] = {wall_seconds(),          log_start_wall_,        low_sum_.critic_loss,
                             low_sum_.actor_loss,     low_sum_.mean_q,        high_sum_.critic_loss,
                             high_sum_.actor_loss,    high_sum_.mean_q,       high_decision_seconds_,
                             high_sum_.actor_dm,      high_sum_.actor_gp,     high_sum_.actor_dpg,
                             high_sum_.dm_grad_norm,  high_sum_.policy_grad_norm,
                             saturated_actions_,      step_distance_,         saturated_subgoals_,
                             window_decisions_};
    w.add_f64("trainer/sums", sums, {18});
    const RngState st = rng_.state();
    w.add_bytes("trainer/rng", &st, sizeof st);
    int64_t csv_bytes[kCsvCount];
    for (int i = 0; i < kCsvCount; ++i) {
        // a row lost to a full disk would be missing after a resume: no checkpoint then
        if (std::fflush(csv_[i]) != 0 || std::ferror(csv_[i]))
            throw std::runtime_error(folder_ + "/" + kCsv[i].name + ": write failed: " + std::strerror(errno));
        csv_bytes[i] = file_size(folder_ + "/" + kCsv[i].name);
    }
    w.add_i64("trainer/csv_bytes", csv_bytes, {uint64_t(kCsvCount)});
    controller_->td3().save(&w, "low");
    manager_->save(&w, "high");
    low_buffer_->save(&w, "replay/low");
    high_buffer_->save(&w, "replay/high");
    std::string error;
    if (!all_finite(w.entries(), &error)) numeric_fault("checkpoint entry " + error + "; it was not written");
    if (!w.write(folder_ + "/checkpoint.bin", &error)) throw std::runtime_error(error);
}

void Trainer::run(const std::function<void(const TrainProgress&)>& progress) {
    while (total_steps_ < config_.steps) {
        run_episode();
        progress_.step = total_steps_;
        if (progress) progress(progress_);
    }
    save_checkpoint();
}

void Trainer::run_episode() {
    const int S = shape_.state_dim, G = shape_.subgoal_dim, A = shape_.action_dim, c = shape_.c;
    Task& task = *task_;
    ++episodes_;   // counts this episode from its start (a checkpoint is taken only at episode ends)
    task.reset(rng_.next_u64(), /*eval=*/false);
    const float* goal = task.desired_goal();
    std::copy(task.observation(), task.observation() + S, obs_.begin());
    std::copy(task.achieved_goal(), task.achieved_goal() + G, ag_.begin());
    const auto propose = [&](const float* obs) {
        copy_zeroed(obs, S, shape_.manager_zeroed_index, high_in_.data());
        std::copy(goal, goal + shape_.goal_dim, high_in_.begin() + S);
        if (total_steps_ < config_.high_warmup_steps) {
            for (int d = 0; d < G; ++d)
                subgoal_[size_t(d)] = rng_.uniform(-shape_.subgoal_bound[size_t(d)], shape_.subgoal_bound[size_t(d)]);
        } else {   // timing.csv times the high level's own decisions only
            const double t0 = now_seconds();
            manager_->propose(high_in_.data(), /*explore=*/true, &rng_, subgoal_.data());
            high_decision_seconds_ += now_seconds() - t0;
            ++high_decisions_;
        }
        if (!all_finite(subgoal_.data(), G)) numeric_fault("the high level proposed a non-finite subgoal");
        window_decisions_ += 1;
        saturated_subgoals_ += components_at_bound(subgoal_.data(), shape_.subgoal_bound, G);
        std::copy(obs, obs + S, seg_start_.begin());
        std::copy(subgoal_.begin(), subgoal_.end(), seg_subgoal_.begin());
    };
    propose(obs_.data());
    double segment_reward = 0;
    int k = 0, t = 0;
    for (bool done = false; !done;) {
        controller_->act(obs_.data(), subgoal_.data(), /*explore=*/true, &rng_, action_.data());
        if (!all_finite(action_.data(), A)) numeric_fault("the controller chose a non-finite action");
        const StepResult r = task.step(action_.data());
        done = r.done;
        ++t;
        ++total_steps_;
        manager_->after_env_step(total_steps_, &rng_, &high_sum_);
        std::copy(task.observation(), task.observation() + S, obs2_.begin());
        std::copy(task.achieved_goal(), task.achieved_goal() + G, ag2_.begin());
        if (!all_finite(obs2_.data(), S) || !std::isfinite(r.reward))
            numeric_fault("the environment returned a non-finite observation or reward");
        controller_->next_subgoal(ag_.data(), subgoal_.data(), ag2_.data(), next_subgoal_.data());
        saturated_actions_ += components_at_bound(action_.data(), shape_.action_bound, A);
        step_distance_ += norm_diff(ag2_.data(), ag_.data(), G);
        const float intrinsic = controller_->intrinsic_reward(ag_.data(), subgoal_.data(), ag2_.data(), action_.data());
        std::copy(obs_.begin(), obs_.end(), seg_states_.begin() + size_t(k) * S);
        std::copy(action_.begin(), action_.end(), seg_actions_.begin() + size_t(k) * A);
        ++k;
        segment_reward += r.reward;
        const bool segment_end = t % c == 0 || done;
        copy_zeroed(obs_.data(), S, shape_.zeroed_index, low_in_.data());
        copy_zeroed(obs2_.data(), S, shape_.zeroed_index, low_in2_.data());
        low_buffer_->add(low_in_.data(), subgoal_.data(), action_.data(), intrinsic, low_in2_.data(),
                         next_subgoal_.data(), config_.inner_dones ? segment_end : done);
        std::swap(obs_, obs2_);
        std::swap(ag_, ag2_);
        std::swap(subgoal_, next_subgoal_);
        if (segment_end) {
            // episodes end on multiples of c (checked by make_hrl_shape), so segments are full
            high_buffer_->add(seg_start_.data(), goal, seg_subgoal_.data(),
                              float(config_.high_reward_scale * segment_reward), obs_.data(), done,
                              seg_states_.data(), seg_actions_.data());
            k = 0;
            segment_reward = 0;
            if (!done) propose(obs_.data());
        }
    }
    train_at_episode_end(t);
    if (total_steps_ >= next_log_) {
        write_train_row();
        while (next_log_ <= total_steps_) next_log_ += config_.log_every;
    }
    if (total_steps_ >= next_eval_) {
        progress_.last_eval = evaluate(evals_done_);
        progress_.has_eval = true;
        write_eval_row(progress_.last_eval);
        ++evals_done_;
        while (next_eval_ <= total_steps_) next_eval_ += config_.eval_every;
    }
    if (total_steps_ >= next_checkpoint_ && total_steps_ < config_.steps) {
        while (next_checkpoint_ <= total_steps_) next_checkpoint_ += config_.checkpoint_every;
        save_checkpoint();
    }
}

void Trainer::train_at_episode_end(int episode_steps) {
    const int low_iters = config_.low_iterations > 0 ? int(config_.low_iterations) : episode_steps;
    const int high_iters = config_.high_iterations > 0 ? int(config_.high_iterations) : (episode_steps + 9) / 10;
    const LowStats lo = controller_->train(*low_buffer_, low_iters, &rng_);
    check_finite("the controller's", lo.critic_loss, lo.actor_loss, lo.mean_q);
    low_sum_.critic_loss += lo.critic_loss, low_sum_.actor_loss += lo.actor_loss, low_sum_.mean_q += lo.mean_q;
    low_sum_.iterations += lo.iterations;
    if (total_steps_ <= config_.high_warmup_steps) return;   // every decision so far was a warm-up one
    const HighStats hi = manager_->train(*high_buffer_, controller_->td3(), high_iters, &rng_);
    check_finite("the manager's", hi.critic_loss, hi.actor_loss, hi.mean_q);
    high_sum_ += hi;
}

void Trainer::numeric_fault(const std::string& what) const {
    throw NumericFault(what + " at step " + std::to_string(total_steps_) + " (episode " +
                       std::to_string(episodes_) + ")");
}

void Trainer::check_finite(const char* level, double critic_loss, double actor_loss, double mean_q) const {
    const std::pair<const char*, double> stats[3] = {
        {"critic loss", critic_loss}, {"actor loss", actor_loss}, {"mean Q value", mean_q}};
    for (const auto& [name, value] : stats)
        if (!std::isfinite(value))
            numeric_fault(std::string(level) + " " + name + " became " + (std::isnan(value) ? "NaN" : "infinite") +
                          " in the updates");
}

void Trainer::write_train_row() {
    const double wall = wall_seconds();
    const double lo_n = std::max(1, low_sum_.iterations), hi_n = std::max(1, high_sum_.iterations);
    const double rate = wall > log_start_wall_ ? double(total_steps_ - log_start_step_) / (wall - log_start_wall_) : 0;
    const HighStats& h = high_sum_;
    const double steps = double(std::max<int64_t>(1, total_steps_ - log_start_step_));
    std::fprintf(csv_[kTrainCsv],
                 "%lld,%lld,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%d,%d,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.1f,%.1f\n",
                 (long long)total_steps_, (long long)episodes_, low_sum_.critic_loss / lo_n,
                 low_sum_.actor_loss / lo_n, low_sum_.mean_q / lo_n, h.critic_loss / hi_n, h.actor_loss / hi_n,
                 h.mean_q / hi_n, h.relabeled_changed, h.gp_fits, h.gp_fit_failures, h.actor_dm / hi_n,
                 h.actor_gp / hi_n, h.actor_dpg / hi_n, h.dm_grad_norm / hi_n, h.policy_grad_norm / hi_n,
                 saturated_subgoals_ / (std::max(1.0, window_decisions_) * shape_.subgoal_dim),
                 saturated_actions_ / (steps * shape_.action_dim), step_distance_ / steps, rate, wall);
    std::fflush(csv_[kTrainCsv]);
    low_sum_ = LowStats();
    high_sum_ = HighStats();
    saturated_actions_ = step_distance_ = saturated_subgoals_ = window_decisions_ = 0;
    log_start_step_ = total_steps_;
    log_start_wall_ = wall;
}

void Trainer::write_eval_row(const EvalResult& r) {
    std::fprintf(csv_[kEvalCsv], "%lld,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.1f\n", (long long)total_steps_,
                 r.success_rate, r.mean_return, r.mean_final_distance, r.reachability, r.subgoal_length,
                 r.subgoal_saturated, wall_seconds());
    std::fflush(csv_[kEvalCsv]);
    std::fprintf(csv_[kTimingCsv], "%lld,%lld,%.6f\n", (long long)total_steps_, (long long)high_decisions_,
                 high_decision_seconds_);
    std::fflush(csv_[kTimingCsv]);
    // the first evaluation episode's path: achieved goal and the active subgoal's target
    const TaskMap map = eval_task_->map();
    const int dx = map.trace_dims[0], dy = map.trace_dims[1], G = shape_.subgoal_dim;
    for (size_t row = 0; row < trace_.size() / size_t(2 * G); ++row) {
        const float* achieved = trace_.data() + row * 2 * G;
        const float* target = achieved + G;
        std::fprintf(csv_[kTraceCsv], "%lld,%zu,%.5g,%.5g,%.5g,%.5g\n", (long long)total_steps_, row + 1, achieved[dx],
                     achieved[dy], target[dx], target[dy]);
    }
    std::fflush(csv_[kTraceCsv]);
}

EvalResult Trainer::evaluate(int64_t index) {
    const int S = shape_.state_dim, G = shape_.subgoal_dim, c = shape_.c;
    Task& task = *eval_task_;
    Rng unused(0);   // actions without exploration draw nothing
    std::vector<float>& obs = obs2_;
    std::vector<float>& ag = ag2_;
    std::vector<float> target(G), subgoal(G), next(G), action(shape_.action_dim);
    EvalResult out;
    double reach_sum = 0, length_sum = 0;
    int64_t reach_n = 0, decisions = 0, saturated = 0;
    for (int e = 0; e < config_.eval_episodes; ++e) {
        const uint64_t seed = eval_episode_seed(config_.seed, index, e);
        task.reset(seed, /*eval=*/true);
        Rng policy_rng(seed, 1);   // the manager's draws, apart from the task's and the training stream
        const float* goal = task.desired_goal();
        const auto propose = [&] {
            copy_zeroed(task.observation(), S, shape_.manager_zeroed_index, high_in_.data());
            std::copy(goal, goal + shape_.goal_dim, high_in_.begin() + S);
            manager_->propose(high_in_.data(), /*explore=*/false, &policy_rng, subgoal.data());
            ++decisions;
            length_sum += norm(subgoal.data(), G);
            saturated += components_at_bound(subgoal.data(), shape_.subgoal_bound, G);
            // where the subgoal asks the low level to be after c steps
            for (int g = 0; g < G; ++g)
                target[size_t(g)] = shape_.relative ? task.achieved_goal()[g] + subgoal[size_t(g)] : subgoal[size_t(g)];
        };
        propose();
        bool success = false;
        double ret = 0;
        if (e == 0) trace_.clear();
        for (int t = 1;; ++t) {
            std::copy(task.observation(), task.observation() + S, obs.begin());
            std::copy(task.achieved_goal(), task.achieved_goal() + G, ag.begin());
            controller_->act(obs.data(), subgoal.data(), /*explore=*/false, &unused, action.data());
            const StepResult r = task.step(action.data());
            success |= r.success;
            ret += r.reward;
            controller_->next_subgoal(ag.data(), subgoal.data(), task.achieved_goal(), next.data());
            std::swap(subgoal, next);
            if (e == 0) {
                trace_.insert(trace_.end(), task.achieved_goal(), task.achieved_goal() + G);
                trace_.insert(trace_.end(), target.begin(), target.end());
            }
            if (t % c == 0) {
                reach_sum += norm_diff(target.data(), task.achieved_goal(), G);
                ++reach_n;
                if (!r.done) propose();
            }
            if (r.done) break;
        }
        out.success_rate += success ? 1.0 : 0.0;
        out.mean_return += ret;
        out.mean_final_distance += task.goal_distance();
    }
    const double n = config_.eval_episodes;
    out.success_rate /= n;
    out.mean_return /= n;
    out.mean_final_distance /= n;
    out.reachability = reach_n > 0 ? reach_sum / double(reach_n) : 0.0;
    out.subgoal_length = decisions > 0 ? length_sum / double(decisions) : 0.0;
    out.subgoal_saturated = decisions > 0 ? double(saturated) / double(decisions * G) : 0.0;
    return out;
}
