#include "rl/hidi_manager.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "diffusion/denoiser_file.h"
#include "diffusion/policy.h"
#include "nn/mlp_file.h"
#include "rl/controller.h"

namespace {

bool fail(std::string* error, const std::string& message) {
    if (error) *error = message;
    return false;
}


DenoiserConfig denoiser_config(const HrlShape& shape, const HidiConfig& h) {
    DenoiserConfig c;
    c.x_dim = shape.subgoal_dim;
    c.cond_dim = shape.high_input_dim();
    c.hidden = h.diffusion_hidden;
    c.steps = h.diffusion_steps;
    return c;
}

void check_config(const HrlShape& shape, const TrainConfig& config) {
    const HidiConfig& h = config.hidi;
    const auto bad = [&](const std::string& what) { throw std::runtime_error(config.method + ": " + what); };
    std::string why;
    if (!denoiser_config_valid(denoiser_config(shape, h), &why)) bad("bad denoiser configuration: " + why);
    if (h.gp_data < h.gp_inducing)
        bad("--gp-data (" + std::to_string(h.gp_data) + ") must be at least --gp-inducing (" +
            std::to_string(h.gp_inducing) + ")");
    for (float b : shape.subgoal_bound)
        if (!(b > 0.0f)) bad("every subgoal bound must be positive");
}

SparseGpConfig gp_config(const HidiConfig& h) {
    SparseGpConfig c;
    c.num_inducing = h.gp_inducing;
    c.ard = h.gp_ard;
    c.adam_steps = h.gp_adam_steps;
    c.adam_lr = h.gp_lr;
    return c;
}

float clamp_bound(float v, float b) { return v < -b ? -b : (v > b ? b : v); }

}  // namespace

bool hidi_variant(const std::string& method, HidiVariant* variant) {
    // the table of spec algorithm.md §4: actor, GP prior, selection
    struct Named {
        const char* name;
        HidiVariant variant;
    };
    static const Named kVariants[] = {
        {"hidi", {true, true, SubgoalSelection::gp_mean}},
        {"hidi-a", {true, true, SubgoalSelection::none}},
        {"hidi-b", {true, false, SubgoalSelection::none}},
        {"hidi-eps", {true, true, SubgoalSelection::uniform}},
        {"hiro-gp", {false, true, SubgoalSelection::gp_mean}},
    };
    for (const Named& n : kVariants)
        if (method == n.name) return *variant = n.variant, true;
    return false;
}

double gp_prior_loss(const float* g0, const double* mean, const double* var, int B, int G,
                     float weight, float* d_g0) {
    double sum = 0.0;
    for (int b = 0; b < B; ++b) {
        const double inv_var = 1.0 / var[b];
        for (int d = 0; d < G; ++d) {
            const size_t k = size_t(b) * G + d;
            const double diff = double(g0[k]) - mean[k];
            sum += 0.5 * diff * diff * inv_var;
            d_g0[k] += float(weight * diff * inv_var / B);
        }
    }
    return sum / B;
}

double dpg_loss(const float* qa, const float* qb, int B, float weight, float* dq) {
    double sum_a = 0.0, sum_abs_b = 0.0;
    for (int b = 0; b < B; ++b) {
        sum_a += qa[b];
        sum_abs_b += std::fabs(double(qb[b]));
    }
    const double normaliser = sum_abs_b / B;
    const float d = float(-weight / (B * normaliser));
    for (int b = 0; b < B; ++b) dq[b] = d;
    return -(sum_a / B) / normaliser;
}

HidiManager::HidiManager(const HrlShape& shape, const TrainConfig& config, const Td3& controller, Rng* rng)
    : shape_(shape),
      hidi_(config.hidi),
      batch_size_(config.high.batch),
      input_dim_(shape.high_input_dim()),
      policy_noise_(float(config.high.policy_noise)),
      noise_clip_(float(config.high.noise_clip)),
      tau_(float(config.high.tau)) {
    if (!hidi_variant(config.method, &variant_))
        throw std::runtime_error("HidiManager: '" + config.method + "' is not a HIDI method");
    check_config(shape, config);
    const int B = batch_size_, G = shape.subgoal_dim, in = input_dim_;
    // critics first, then the actor, as the reference builds them
    const Td3Config td3 = level_td3_config(config.high, in, G, shape.subgoal_bound);
    critic_ = TwinCritic(td3, rng);
    if (variant_.diffusion) {
        schedule_ = VpSchedule(hidi_.diffusion_steps);
        denoiser_ = Denoiser(denoiser_config(shape, hidi_), &actor_);
        denoiser_.init_default(actor_.values(), rng);
        acting_ = DdpmSampler(denoiser_, schedule_, B, SamplerMode::acting);
        deciding_ = DdpmSampler(denoiser_, schedule_, 1, SamplerMode::acting_packed);
        chain_ = DdpmSampler(denoiser_, schedule_, B, SamplerMode::differentiable);
        dm_ = NoisePredictionLoss(denoiser_, schedule_, B);
        actor_adam_ = Adam(actor_.size(), AdamConfig{hidi_.diffusion_lr, 0.9, 0.999, 1e-8, 0.0});
        draw_steps_.resize(size_t(B));
        draw_eps_.resize(size_t(B) * G);
        draw_chain_.resize(size_t(chain_.noise_size(B)));
        dm_grads_.resize(size_t(actor_.size()));
    } else {
        policy_ = Mlp({in, td3.hidden, td3.hidden, G}, Activation::relu, Activation::tanh, &actor_);
        policy_.init_default(actor_.values(), rng);
        actor_adam_ = Adam(actor_.size(), AdamConfig{td3.actor_lr, 0.9, 0.999, 1e-8, 0.0});
        act_tape_ = MlpTape(policy_, 1);
        train_tape_ = MlpTape(policy_, B);
    }
    target_ = actor_;
    if (variant_.gp_prior) {
        gp_ = std::make_unique<SparseGp>(in, G, hidi_.gp_data, gp_config(hidi_));
        gp_x_.resize(size_t(hidi_.gp_data) * in);
        gp_y_.resize(size_t(hidi_.gp_data) * G);
    }
    batch_ = ManagerBatch(shape, config, controller);
    target_g_.resize(size_t(B) * G);
    sample_.resize(size_t(B) * G);
    x0_.resize(size_t(B) * G);
    g0_.resize(size_t(B) * G);
    d_g0_.resize(size_t(B) * G);
    q1_.resize(size_t(B));
    q2_.resize(size_t(B));
    dq_.resize(size_t(B));
    x_double_.resize(size_t(B) * in);
    gp_mean_.resize(size_t(B) * G);
    gp_var_.resize(size_t(B));
}

void HidiManager::scale_to_bounds(const float* unit, int B, float* g) const {
    const int G = shape_.subgoal_dim;
    for (int b = 0; b < B; ++b)
        for (int d = 0; d < G; ++d) g[size_t(b) * G + d] = unit[size_t(b) * G + d] * shape_.subgoal_bound[size_t(d)];
}

void HidiManager::actor_subgoals(const float* params, const float* x, int B, Rng* rng, float* g) {
    const float* unit;
    if (variant_.diffusion) {
        acting_.sample(params, x, B, rng, sample_.data());
        unit = sample_.data();
    } else {
        unit = policy_.forward(params, x, B, B == 1 ? &act_tape_ : &train_tape_);
    }
    scale_to_bounds(unit, B, g);
}

void HidiManager::actor_decision(const float* x, Rng* rng, float* g) {
    if (!variant_.diffusion) return actor_subgoals(actor_.values(), x, 1, rng, g);
    // the actor changes only in actor_update (counted by updates_), load and actor_params()
    if (decision_packed_at_ != updates_) {
        deciding_.prepare(actor_.values());
        decision_packed_at_ = updates_;
    }
    deciding_.sample_prepared(x, 1, rng, sample_.data());
    scale_to_bounds(sample_.data(), 1, g);
}

void HidiManager::predict_gp(const float* x, int B) {
    const size_t n = size_t(B) * input_dim_;
    for (size_t k = 0; k < n; ++k) x_double_[k] = x[k];
    gp_->predict(x_double_.data(), B, gp_mean_.data(), gp_var_.data(), /*with_noise=*/true);
}

void HidiManager::propose(const float* input, bool explore, Rng* rng, float* subgoal) {
    const int G = shape_.subgoal_dim;
    const float* bound = shape_.subgoal_bound.data();
    // the selection rule: while training, and at evaluation unless turned off
    bool selected = false;
    if (explore || hidi_.eval_selection) {
        if (variant_.selection == SubgoalSelection::gp_mean && gp_ && gp_->fitted() &&
            rng->uniform() < float(hidi_.epsilon)) {
            predict_gp(input, 1);
            for (int d = 0; d < G; ++d) subgoal[d] = clamp_bound(float(gp_mean_[size_t(d)]), bound[d]);
            selected = true;
        } else if (variant_.selection == SubgoalSelection::uniform && rng->uniform() < float(hidi_.epsilon)) {
            for (int d = 0; d < G; ++d) subgoal[d] = rng->uniform(-bound[d], bound[d]);
            selected = true;
        }
    }
    if (!selected) actor_decision(input, rng, subgoal);
    if (!explore) return;
    for (int d = 0; d < G; ++d) subgoal[d] = clamp_bound(subgoal[d] + shape_.high_noise * rng->normal(), bound[d]);
}

void HidiManager::target_subgoals(const float* x2, int B, Rng* rng) {
    const int G = shape_.subgoal_dim;
    actor_subgoals(target_.values(), x2, B, rng, target_g_.data());
    // TD3 target smoothing, in subgoal units
    for (int b = 0; b < B; ++b)
        for (int d = 0; d < G; ++d) {
            const size_t k = size_t(b) * G + d;
            float noise = rng->normal() * policy_noise_;
            noise = noise < -noise_clip_ ? -noise_clip_ : (noise > noise_clip_ ? noise_clip_ : noise);
            target_g_[k] = clamp_bound(target_g_[k] + noise, shape_.subgoal_bound[size_t(d)]);
        }
}

HidiActorLoss HidiManager::actor_loss(const float* x, const float* subgoal, int B, const HidiActorDraws& draws) {
    const int G = shape_.subgoal_dim;
    const float* bound = shape_.subgoal_bound.data();
    HidiActorLoss loss;
    actor_.zero_grad();
    const float* unit;   // the actor's output in [-1, 1], g0 = unit * bound
    if (variant_.diffusion) {
        // L_dm on the normalised relabeled subgoals
        for (int b = 0; b < B; ++b)
            for (int d = 0; d < G; ++d) x0_[size_t(b) * G + d] = subgoal[size_t(b) * G + d] / bound[d];
        loss.dm = dm_.loss_with_noise(actor_.values(), actor_.grads(), x0_.data(), x, draws.steps, draws.eps, B);
        std::copy(actor_.grads(), actor_.grads() + actor_.size(), dm_grads_.begin());
        loss.dm_grad_norm = grad_norm(actor_);
        // g0 through the whole chain
        chain_.sample_with_noise(actor_.values(), x, B, draws.chain, sample_.data());
        unit = sample_.data();
    } else {
        unit = policy_.forward(actor_.values(), x, B, &train_tape_);
    }
    for (int b = 0; b < B; ++b)
        for (int d = 0; d < G; ++d) g0_[size_t(b) * G + d] = unit[size_t(b) * G + d] * bound[d];
    // L_dpg through the critic: normalised and swapped (diffusion), or -mean Q1 (TD3); the
    // critic writes d_g0_, the GP prior adds to it
    if (variant_.diffusion) {
        critic_.q_values(x, g0_.data(), B, q1_.data(), q2_.data());
        const float* qa = draws.swap ? q2_.data() : q1_.data();
        const float* qb = draws.swap ? q1_.data() : q2_.data();
        loss.dpg = dpg_loss(qa, qb, B, float(hidi_.eta), dq_.data());
        critic_.action_gradient(draws.swap ? 1 : 0, dq_.data(), d_g0_.data());
        loss.total = loss.dm + hidi_.eta * loss.dpg;
    } else {
        critic_.q_values(x, g0_.data(), B, q1_.data(), nullptr);
        double sum_q = 0.0;
        for (int b = 0; b < B; ++b) sum_q += q1_[size_t(b)];
        const float dq = -1.0f / float(B);
        for (int b = 0; b < B; ++b) dq_[size_t(b)] = dq;
        critic_.action_gradient(0, dq_.data(), d_g0_.data());
        loss.dpg = -sum_q / B;
        loss.total = loss.dpg;
    }
    // L_gp once the GP has been fitted
    if (variant_.gp_prior && gp_->fitted()) {
        predict_gp(x, B);
        loss.gp = gp_prior_loss(g0_.data(), gp_mean_.data(), gp_var_.data(), B, G, float(hidi_.psi), d_g0_.data());
        loss.total += hidi_.psi * loss.gp;
        loss.used_gp = true;
    }
    // back through g0 = unit * bound, then the chain or the actor
    for (int b = 0; b < B; ++b)
        for (int d = 0; d < G; ++d) d_g0_[size_t(b) * G + d] *= bound[d];
    if (variant_.diffusion) {
        chain_.backward(actor_.values(), actor_.grads(), d_g0_.data());
        loss.policy_grad_norm = grad_distance(actor_, dm_grads_.data());
    } else {
        policy_.backward(actor_.values(), actor_.grads(), &train_tape_, d_g0_.data(), nullptr);
        loss.policy_grad_norm = grad_norm(actor_);
    }
    return loss;
}

void HidiManager::update_target() {
    if (!variant_.diffusion) {
        polyak_update(actor_, tau_, &target_);
        return;
    }
    if (updates_ >= hidi_.ema_start && updates_ % hidi_.ema_every == 0) {
        polyak_update(actor_, float(1.0 - hidi_.ema_decay), &target_);
        ++ema_updates_;
    }
}

HidiActorLoss HidiManager::actor_update(const float* x, const float* subgoal, int B, Rng* rng) {
    HidiActorDraws draws;
    if (variant_.diffusion) {
        const int G = shape_.subgoal_dim, N = schedule_.steps;
        for (int b = 0; b < B; ++b) draw_steps_[size_t(b)] = int(rng->below(uint64_t(N)));
        for (int k = 0; k < B * G; ++k) draw_eps_[size_t(k)] = rng->normal();
        const int n = chain_.noise_size(B);
        for (int k = 0; k < n; ++k) draw_chain_[size_t(k)] = rng->normal();
        draws.steps = draw_steps_.data();
        draws.eps = draw_eps_.data();
        draws.chain = draw_chain_.data();
        draws.swap = rng->uniform() < 0.5f;
    }
    const HidiActorLoss loss = actor_loss(x, subgoal, B, draws);
    if (variant_.diffusion && hidi_.diffusion_grad_clip > 0)
        clip_grad_norm(&actor_, float(hidi_.diffusion_grad_clip));
    actor_adam_.step(&actor_);
    ++updates_;
    update_target();
    return loss;
}

void HidiManager::add_gp_pairs(const float* x, const float* subgoal, int B) {
    const int in = input_dim_, G = shape_.subgoal_dim, capacity = hidi_.gp_data;
    for (int b = 0; b < B; ++b) {
        double* xr = gp_x_.data() + size_t(gp_position_) * in;
        double* yr = gp_y_.data() + size_t(gp_position_) * G;
        for (int k = 0; k < in; ++k) xr[k] = x[size_t(b) * in + k];
        for (int d = 0; d < G; ++d) yr[d] = subgoal[size_t(b) * G + d];
        gp_position_ = (gp_position_ + 1) % capacity;
        gp_size_ = std::min(gp_size_ + 1, capacity);
    }
}

bool HidiManager::refit_gp(Rng* rng) {
    if (gp_->fit(gp_x_.data(), gp_y_.data(), gp_size_, *rng, &gp_error_)) {
        ++gp_fits_;
        return true;
    }
    ++gp_failures_;
    return false;
}

void HidiManager::after_env_step(int64_t steps, Rng* rng, HighStats* stats) {
    if (!gp_ || steps % hidi_.gp_refit_every != 0 || gp_size_ < hidi_.gp_inducing) return;
    if (refit_gp(rng))
        ++stats->gp_fits;
    else
        ++stats->gp_fit_failures;
}

HighStats HidiManager::train(const HighReplayBuffer& buffer, const Td3& controller, int iterations, Rng* rng) {
    HighStats stats;
    if (buffer.size() == 0) return stats;
    const int B = batch_size_;
    for (int it = 0; it < iterations; ++it) {
        batch_.sample(buffer, controller, rng, &stats);
        const float* x = batch_.x();
        const float* x2 = batch_.x2();
        const float* subgoals = batch_.subgoals();
        const HighBatch& t = batch_.transitions();
        target_subgoals(x2, B, rng);
        // the critic's target moves in its Adam pass: the actor step reads only the online critic
        const CriticStats c =
            critic_.update(x, subgoals, t.reward.data(), x2, t.done.data(), target_g_.data(), B, true);
        const HidiActorLoss a = actor_update(x, subgoals, B, rng);
        if (gp_) add_gp_pairs(x, subgoals, B);
        stats.critic_loss += c.loss;
        stats.actor_loss += a.total;
        stats.actor_dm += a.dm;
        stats.actor_gp += a.gp;
        stats.actor_dpg += a.dpg;
        stats.dm_grad_norm += a.dm_grad_norm;
        stats.policy_grad_norm += a.policy_grad_norm;
        stats.mean_q += c.mean_q1;
        ++stats.iterations;
    }
    return stats;
}

void HidiManager::save(TensorFileWriter* writer, const std::string& prefix) const {
    if (variant_.diffusion) {
        denoiser_export(denoiser_, actor_.values(), prefix + "/actor", writer);
        denoiser_export(denoiser_, target_.values(), prefix + "/actor_target", writer);
    } else {
        mlp_export(policy_, actor_.values(), prefix + "/actor", writer);
        mlp_export(policy_, target_.values(), prefix + "/actor_target", writer);
    }
    adam_save(actor_adam_, prefix + "/actor_adam", writer);
    critic_.save(writer, prefix + "/critic");
    const int64_t counters[4] = {updates_, ema_updates_, gp_fits_, gp_failures_};
    writer->add_i64(prefix + "/counters", counters, {4});
    if (!gp_) return;
    gp_->save(prefix + "/gp", writer);
    const int64_t ring[2] = {gp_position_, gp_size_};
    writer->add_i64(prefix + "/gp_data/ring", ring, {2});
    writer->add_f64(prefix + "/gp_data/x", gp_x_.data(), {uint64_t(gp_size_), uint64_t(input_dim_)});
    writer->add_f64(prefix + "/gp_data/y", gp_y_.data(), {uint64_t(gp_size_), uint64_t(shape_.subgoal_dim)});
}

void HidiManager::export_policy(TensorFileWriter* writer, const std::string& prefix) const {
    // the rule propose applies when not exploring
    int64_t selection = kSelectNone;
    if (hidi_.eval_selection && variant_.selection == SubgoalSelection::gp_mean) selection = kSelectGpMean;
    if (hidi_.eval_selection && variant_.selection == SubgoalSelection::uniform) selection = kSelectUniform;
    const bool gp_fitted = selection == kSelectGpMean && gp_ && gp_->fitted();
    const int64_t kind[3] = {variant_.diffusion ? kHighDiffusion : kHighTd3, selection, gp_fitted ? 1 : 0};
    writer->add_i64(prefix + "/kind", kind, {3});
    writer->add_f64(prefix + "/epsilon", &hidi_.epsilon, {1});
    if (variant_.diffusion)
        denoiser_export(denoiser_, actor_.values(), prefix + "/actor", writer);
    else
        mlp_export(policy_, actor_.values(), prefix + "/actor", writer);
    if (gp_fitted) gp_->posterior().save(prefix + "/gp", writer);
}

bool HidiManager::load(const TensorFile& file, const std::string& prefix, std::string* error) {
    // everything into copies first, committed only when all of it loaded
    ParamStore actor = actor_, target = target_;
    Adam adam = actor_adam_;
    TwinCritic critic = critic_;
    const bool nets_ok = variant_.diffusion
                             ? denoiser_import(denoiser_, file, prefix + "/actor", actor.values(), error) &&
                                   denoiser_import(denoiser_, file, prefix + "/actor_target", target.values(), error)
                             : mlp_import(policy_, file, prefix + "/actor", actor.values(), error) &&
                                   mlp_import(policy_, file, prefix + "/actor_target", target.values(), error);
    int64_t counters[4] = {0, 0, 0, 0};
    if (!nets_ok || !adam_load(file, prefix + "/actor_adam", &adam, error) ||
        !critic.load(file, prefix + "/critic", error) ||
        !file.read_i64(prefix + "/counters", counters, {4}, error))
        return false;
    for (int64_t c : counters)
        if (c < 0) return fail(error, prefix + "/counters: negative count");
    std::unique_ptr<SparseGp> gp;
    std::vector<double> gp_x, gp_y;
    int64_t ring[2] = {0, 0};
    if (gp_) {
        gp = std::make_unique<SparseGp>(*gp_);
        if (!gp->load(file, prefix + "/gp", error) ||
            !file.read_i64(prefix + "/gp_data/ring", ring, {2}, error))
            return false;
        if (ring[1] < 0 || ring[1] > hidi_.gp_data || ring[0] < 0 || ring[0] >= hidi_.gp_data ||
            (ring[1] < hidi_.gp_data && ring[0] != ring[1] % hidi_.gp_data))
            return fail(error, prefix + "/gp_data/ring: position " + std::to_string(ring[0]) + " and size " +
                                   std::to_string(ring[1]) + " do not fit a ring of " +
                                   std::to_string(hidi_.gp_data) + " pairs");
        gp_x.assign(gp_x_.size(), 0.0);
        gp_y.assign(gp_y_.size(), 0.0);
        if (!file.read_f64(prefix + "/gp_data/x", gp_x.data(), {uint64_t(ring[1]), uint64_t(input_dim_)}, error) ||
            !file.read_f64(prefix + "/gp_data/y", gp_y.data(), {uint64_t(ring[1]), uint64_t(shape_.subgoal_dim)},
                           error))
            return false;
    }
    actor_ = actor;
    decision_packed_at_ = -1;
    target_ = target;
    actor_adam_ = adam;
    critic_ = critic;
    updates_ = counters[0], ema_updates_ = counters[1], gp_fits_ = counters[2], gp_failures_ = counters[3];
    if (gp_) {
        gp_ = std::move(gp);
        gp_x_ = gp_x;
        gp_y_ = gp_y;
        gp_position_ = int(ring[0]);
        gp_size_ = int(ring[1]);
    }
    return true;
}
