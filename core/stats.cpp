#include "core/stats.h"

#include <algorithm>

#include "core/rng.h"

double interquartile_mean(const double* values, int n, double* scratch) {
    std::copy(values, values + n, scratch);
    std::sort(scratch, scratch + n);
    const int cut = n / 4;
    double sum = 0;
    for (int i = cut; i < n - cut; ++i) sum += scratch[i];
    return sum / double(n - 2 * cut);
}

double sample_mean(const double* values, int n, double* scratch) {
    double sum = 0;
    for (int i = 0; i < n; ++i) sum += values[i];
    return sum / double(n);
}

double sorted_quantile(const double* sorted, int n, double p) {
    const double pos = p * double(n - 1);
    const int below = std::min(int(pos), n - 1);
    const int above = std::min(below + 1, n - 1);
    const double frac = pos - double(below);
    return sorted[below] + frac * (sorted[above] - sorted[below]);
}

bool bootstrap_distribution(const std::vector<std::vector<double>>& strata, SampleStatistic statistic,
                            int resamples, uint64_t seed, double* out, std::string* error) {
    if (strata.empty() || resamples <= 0) {
        if (error) *error = "bootstrap: needs at least one stratum and one resample";
        return false;
    }
    size_t total = 0;
    for (const std::vector<double>& s : strata) {
        if (s.empty()) {
            if (error) *error = "bootstrap: a stratum is empty";
            return false;
        }
        total += s.size();
    }
    std::vector<double> pool(total), scratch(total);   // (total) one resample, pooled
    Rng rng(seed);
    for (int r = 0; r < resamples; ++r) {
        // draw within each stratum, with replacement, as many values as it holds
        size_t k = 0;
        for (const std::vector<double>& s : strata)
            for (size_t i = 0; i < s.size(); ++i) pool[k++] = s[size_t(rng.below(s.size()))];
        out[r] = statistic(pool.data(), int(total), scratch.data());
    }
    return true;
}

bool stratified_bootstrap(const std::vector<std::vector<double>>& strata, SampleStatistic statistic,
                          int resamples, double confidence, uint64_t seed, BootstrapInterval* out,
                          std::string* error) {
    if (!(confidence > 0 && confidence < 1)) {
        if (error) *error = "bootstrap: confidence must be in (0, 1)";
        return false;
    }
    std::vector<double> dist(size_t(resamples > 0 ? resamples : 0));   // (resamples)
    if (!bootstrap_distribution(strata, statistic, resamples, seed, dist.data(), error)) return false;
    std::sort(dist.begin(), dist.end());

    // the estimate on all values pooled
    std::vector<double> all, scratch;
    for (const std::vector<double>& s : strata) all.insert(all.end(), s.begin(), s.end());
    scratch.resize(all.size());
    out->estimate = statistic(all.data(), int(all.size()), scratch.data());
    out->lo = sorted_quantile(dist.data(), resamples, 0.5 * (1 - confidence));
    out->hi = sorted_quantile(dist.data(), resamples, 0.5 * (1 + confidence));
    return true;
}
