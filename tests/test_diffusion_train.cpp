// A conditional DDPM (the spec's N = 5 VP chain, a small denoiser) trained with Adam on L_dm
// reproduces a known 2-D conditional mixture: the condition c = +1 puts equal mass on the modes
// (0.5, 0.5) and (-0.5, -0.5), c = -1 on (0.5, -0.5) and (-0.5, 0.5), each an isotropic
// Gaussian of std 0.05. Samples drawn for each condition are assigned to the nearest of the four
// centres; they must land at that condition's modes, split evenly between its two.
//
// A five-step chain cannot reproduce the mixture exactly even with the ideal noise predictor: its
// last step returns E[x0 | x_1], which pulls samples towards the other mode (to a mean of about
// +-0.375 for a centre at +-0.5). So the mode means are compared with those of the ideal chain,
// computed here in double with the closed-form posterior mean of the mixture. An untrained model
// must fail the same checks.
#include <cmath>
#include <cstdio>
#include <vector>

#include "core/rng.h"
#include "diffusion/ddpm_sampler.h"
#include "diffusion/noise_loss.h"
#include "nn/adam.h"
#include "tests/check.h"

namespace {

// the four centres; those of condition +1 are 0 and 1, of -1 are 2 and 3
const double kCentres[4][2] = {{0.5, 0.5}, {-0.5, -0.5}, {0.5, -0.5}, {-0.5, 0.5}};
constexpr double kModeStd = 0.05;

// the first centre of condition c
int first_mode(float c) { return c > 0 ? 0 : 2; }

// one draw (x0 (2), its condition c) of the mixture
void draw_pair(Rng* rng, float* x0, float* c) {
    *c = rng->uniform() < 0.5f ? 1.0f : -1.0f;
    const int mode = first_mode(*c) + (rng->uniform() < 0.5f ? 1 : 0);
    x0[0] = float(kCentres[mode][0] + kModeStd * rng->normal_double());
    x0[1] = float(kCentres[mode][1] + kModeStd * rng->normal_double());
}

// E[x0 | x_t] (2) under condition c's two modes, x_t = sqrt(abar) x0 + sqrt(1 - abar) eps:
// given mode mu, x_t ~ N(sqrt(abar) mu, v I) with v = abar s^2 + 1 - abar, and
// E[x0 | x_t, mu] = mu + s^2 sqrt(abar) / v (x_t - sqrt(abar) mu)
void ideal_posterior_mean(const double* xt, double abar, float c, double* out) {
    const double v = abar * kModeStd * kModeStd + 1.0 - abar, ra = std::sqrt(abar);
    double logw[2], mean[2][2];
    for (int m = 0; m < 2; ++m) {
        const double* mu = kCentres[first_mode(c) + m];
        const double d0 = xt[0] - ra * mu[0], d1 = xt[1] - ra * mu[1];
        logw[m] = -(d0 * d0 + d1 * d1) / (2.0 * v);
        mean[m][0] = mu[0] + kModeStd * kModeStd * ra / v * d0;
        mean[m][1] = mu[1] + kModeStd * kModeStd * ra / v * d1;
    }
    const double w1 = 1.0 / (1.0 + std::exp(logw[0] - logw[1]));   // weight of mode 1
    for (int j = 0; j < 2; ++j) out[j] = (1.0 - w1) * mean[0][j] + w1 * mean[1][j];
}

double clamp_unit(double v) { return v < -1.0 ? -1.0 : (v > 1.0 ? 1.0 : v); }

// n samples (n x 2) of the reverse chain with the ideal noise predictor, for which the chain's
// x0 is exactly the posterior mean, in double
std::vector<float> ideal_samples(const VpSchedule& s, float c, int n, Rng* rng) {
    std::vector<float> out(size_t(n) * 2);
    for (int r = 0; r < n; ++r) {
        double x[2] = {rng->normal_double(), rng->normal_double()};
        for (int i = s.steps - 1; i >= 0; --i) {
            double x0[2];
            ideal_posterior_mean(x, s.alpha_bar[i], c, x0);
            for (int j = 0; j < 2; ++j) {
                x[j] = s.posterior_c1[i] * clamp_unit(x0[j]) + s.posterior_c2[i] * x[j];
                if (i > 0) x[j] += s.posterior_std[i] * rng->normal_double();
            }
        }
        for (int j = 0; j < 2; ++j) out[size_t(r) * 2 + j] = float(clamp_unit(x[j]));
    }
    return out;
}

struct ModeStats {
    double on_own_modes = 0;           // fraction nearest to one of their condition's modes
    double share[2] = {0, 0};          // fraction at each of the condition's two modes
    double mean[2][2] = {{0, 0}, {0, 0}};   // the mean of each mode's samples
};

// statistics of samples (n x 2) drawn for condition c
ModeStats mode_stats(const std::vector<float>& x, int n, float c) {
    ModeStats st;
    int count[2] = {0, 0};
    for (int r = 0; r < n; ++r) {
        const float* p = &x[size_t(r) * 2];
        int best = 0;
        double best_d = 1e9;
        for (int m = 0; m < 4; ++m) {
            const double d0 = p[0] - kCentres[m][0], d1 = p[1] - kCentres[m][1];
            if (d0 * d0 + d1 * d1 < best_d) best_d = d0 * d0 + d1 * d1, best = m;
        }
        const int own = best - first_mode(c);
        if (own != 0 && own != 1) continue;
        count[own] += 1;
        st.mean[own][0] += p[0];
        st.mean[own][1] += p[1];
    }
    st.on_own_modes = double(count[0] + count[1]) / n;
    for (int m = 0; m < 2; ++m) {
        st.share[m] = double(count[m]) / n;
        for (int j = 0; j < 2; ++j) st.mean[m][j] = count[m] ? st.mean[m][j] / count[m] : 1e9;
    }
    return st;
}

// the reproduction criteria for 512 samples: at least 90% on the condition's modes (the ideal
// chain: 99.8%), each mode holding 35-65% (an even split has std 2.2%), each mode's mean within
// 0.06 of the ideal chain's (the sampling error of such a mean is about 0.01)
bool reproduces(const ModeStats& st, const ModeStats& ideal) {
    bool ok = st.on_own_modes >= 0.9;
    for (int m = 0; m < 2; ++m) {
        ok = ok && st.share[m] >= 0.35 && st.share[m] <= 0.65;
        for (int j = 0; j < 2; ++j) ok = ok && std::fabs(st.mean[m][j] - ideal.mean[m][j]) <= 0.06;
    }
    return ok;
}

// samples 512 rows for each condition from the model and checks them against the ideal chain's
// statistics (20000 samples); prints the figures
bool model_reproduces(const Denoiser& net, const ParamStore& params, const char* label) {
    const int n = 512, n_ideal = 20000;
    const VpSchedule schedule(net.config().steps);
    DdpmSampler sampler(net, schedule, n, SamplerMode::acting);
    std::vector<float> cond(static_cast<size_t>(n)), x(size_t(n) * 2);
    Rng rng(2024);
    bool ok = true;
    for (float c : {1.0f, -1.0f}) {
        for (float& v : cond) v = c;
        sampler.sample(params.values(), cond.data(), n, &rng, x.data());
        for (float v : x) CHECK(v >= -1.0f && v <= 1.0f);
        const ModeStats st = mode_stats(x, n, c);
        const ModeStats ideal = mode_stats(ideal_samples(schedule, c, n_ideal, &rng), n_ideal, c);
        CHECK(ideal.on_own_modes > 0.99);   // the reference itself is right
        std::printf("%s c=%+.0f: on own modes %.3f, shares %.3f %.3f, means (%.3f %.3f) (%.3f %.3f);"
                    " ideal chain means (%.3f %.3f) (%.3f %.3f)\n",
                    label, c, st.on_own_modes, st.share[0], st.share[1], st.mean[0][0],
                    st.mean[0][1], st.mean[1][0], st.mean[1][1], ideal.mean[0][0],
                    ideal.mean[0][1], ideal.mean[1][0], ideal.mean[1][1]);
        ok = ok && reproduces(st, ideal);
    }
    return ok;
}

}  // namespace

int main() {
    DenoiserConfig config;
    config.x_dim = 2;
    config.cond_dim = 1;
    config.hidden = 64;
    config.steps = 5;
    ParamStore params;
    Denoiser net(config, &params);
    Rng rng(77);
    net.init_default(params.values(), &rng);
    CHECK(!model_reproduces(net, params, "untrained"));

    // Adam on L_dm with fresh draws of the mixture every step, the rate decaying linearly from
    // 2e-3 to 2e-4 so that the last steps' noise does not move the modes
    const int B = 128, iterations = 3000;
    NoisePredictionLoss dm(net, VpSchedule(config.steps), B);
    Adam adam(params.size(), AdamConfig{2e-3, 0.9, 0.999, 1e-8, 0.0});
    std::vector<float> x0(size_t(B) * 2), cond(static_cast<size_t>(B));
    double first_loss = 0, last_loss = 0;
    for (int it = 0; it < iterations; ++it) {
        for (int r = 0; r < B; ++r) draw_pair(&rng, &x0[size_t(r) * 2], &cond[size_t(r)]);
        params.zero_grad();
        const float loss = dm.loss_and_backward(params.values(), params.grads(), x0.data(),
                                                cond.data(), B, &rng);
        adam.config.lr = 2e-3 * (1.0 - 0.9 * it / iterations);
        adam.step(&params);
        if (it < 100) first_loss += loss / 100.0;
        if (it >= iterations - 100) last_loss += loss / 100.0;
    }
    std::printf("L_dm: first 100 steps %.4f, last 100 steps %.4f\n", first_loss, last_loss);
    CHECK(last_loss < 0.6 * first_loss);
    CHECK(model_reproduces(net, params, "trained"));
    return 0;
}
