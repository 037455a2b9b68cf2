// Summary statistics for reporting results over runs (spec results.md): the interquartile mean
// and the stratified percentile bootstrap that gives its confidence interval. Example:
//
//   std::vector<std::vector<double>> strata = {{0.9, 1.0, 0.8, 0.95}};   // one task, 4 runs
//   BootstrapInterval ci;
//   std::string error;
//   if (!stratified_bootstrap(strata, interquartile_mean, 2000, 0.95, 7, &ci, &error)) ...
//   // ci.estimate is the IQM of all runs; [ci.lo, ci.hi] its 95% percentile interval
#pragma once
#include <cstdint>
#include <string>
#include <vector>

// a statistic of n values; scratch (n) may be overwritten, values must not be
using SampleStatistic = double (*)(const double* values, int n, double* scratch);

// mean of the middle 50%: sorts a copy in scratch (n) and drops floor(n / 4) values from each end
// (the convention of scipy.stats.trim_mean(x, 0.25), which rliable's IQM uses); n > 0
double interquartile_mean(const double* values, int n, double* scratch);
// the plain mean (scratch unused); n > 0
double sample_mean(const double* values, int n, double* scratch);

// the p-quantile (0 <= p <= 1) of sorted (n) values, interpolating linearly between order
// statistics at position p * (n - 1) (numpy's default percentile)
double sorted_quantile(const double* sorted, int n, double p);

// the statistic of resampled data, once per resample: each resample draws, within each stratum,
// as many values as it holds, uniformly with replacement, pools the draws of all strata and
// applies statistic to the pool. out (resamples) receives them in draw order. Every stratum must
// be non-empty; false with *error set otherwise. Same seed -> same bits.
bool bootstrap_distribution(const std::vector<std::vector<double>>& strata, SampleStatistic statistic,
                            int resamples, uint64_t seed, double* out, std::string* error);

struct BootstrapInterval {
    double estimate = 0;   // the statistic of all values pooled
    double lo = 0, hi = 0; // percentile interval of the bootstrap distribution
};

// estimate plus the (confidence) percentile interval: the (1 - confidence) / 2 and
// (1 + confidence) / 2 quantiles of bootstrap_distribution
bool stratified_bootstrap(const std::vector<std::vector<double>>& strata, SampleStatistic statistic,
                          int resamples, double confidence, uint64_t seed, BootstrapInterval* out,
                          std::string* error);
