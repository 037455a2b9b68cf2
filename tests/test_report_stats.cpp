// IQM and the stratified percentile bootstrap (core/stats.h) against values worked out by hand
// and against exact bootstrap distributions enumerated here.
#include <algorithm>
#include <cmath>
#include <vector>

#include "core/stats.h"
#include "tests/check.h"

namespace {

double iqm(std::vector<double> v) {
    std::vector<double> scratch(v.size());
    return interquartile_mean(v.data(), int(v.size()), scratch.data());
}

// the exact quantile function of a discrete distribution: smallest atom whose cdf reaches p
double exact_quantile(std::vector<std::pair<double, double>> atoms, double p) {
    std::sort(atoms.begin(), atoms.end());
    double cdf = 0;
    for (const auto& [value, prob] : atoms) {
        cdf += prob;
        if (cdf >= p - 1e-12) return value;
    }
    return atoms.back().first;
}

}  // namespace

int main() {
    // IQM by hand (scipy trim_mean(x, 0.25): floor(n/4) cut from each end)
    CHECK_NEAR(iqm({5}), 5, 0);
    CHECK_NEAR(iqm({1, 3}), 2, 1e-15);
    CHECK_NEAR(iqm({3, 1, 2}), 2, 1e-15);                                   // n=3: nothing cut
    CHECK_NEAR(iqm({4, 1, 3, 2}), 2.5, 1e-15);                              // n=4: mean of 2, 3
    CHECK_NEAR(iqm({10, 0, 1, 2, 3}), 2, 1e-15);                            // n=5: mean of 1, 2, 3
    CHECK_NEAR(iqm({0.9, 0.1, 0.5, 0.7, 0.3, 0.6, 0.2, 0.8, 1.0, 0.4}), 0.55, 1e-15);   // n=10: 0.3..0.8
    CHECK_NEAR(iqm({100, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, -100}), 0.5, 1e-15); // outliers cut

    // quantiles interpolate linearly at p (n - 1)
    const double sorted[5] = {0, 1, 2, 3, 10};
    CHECK_NEAR(sorted_quantile(sorted, 5, 0.0), 0, 0);
    CHECK_NEAR(sorted_quantile(sorted, 5, 1.0), 10, 0);
    CHECK_NEAR(sorted_quantile(sorted, 5, 0.5), 2, 0);
    CHECK_NEAR(sorted_quantile(sorted, 5, 0.875), 3 + 0.5 * 7, 1e-12);   // position 3.5

    std::string error;
    BootstrapInterval ci;
    // a constant stratum: every resample gives the same value
    CHECK(stratified_bootstrap({{0.7, 0.7, 0.7}}, interquartile_mean, 200, 0.95, 1, &ci, &error));
    CHECK_NEAR(ci.estimate, 0.7, 1e-15);
    CHECK_NEAR(ci.lo, 0.7, 1e-15);
    CHECK_NEAR(ci.hi, 0.7, 1e-15);
    // bad inputs are refused with a message
    CHECK(!stratified_bootstrap({{1.0}, {}}, sample_mean, 10, 0.95, 1, &ci, &error) && !error.empty());
    CHECK(!stratified_bootstrap({{1.0}}, sample_mean, 10, 1.5, 1, &ci, &error));

    // same seed -> same bits, another seed -> other draws
    const std::vector<std::vector<double>> data = {{0.1, 0.4, 0.35, 0.8, 0.55}, {0.9, 0.95, 0.6}};
    std::vector<double> d1(500), d2(500), d3(500);
    CHECK(bootstrap_distribution(data, interquartile_mean, 500, 11, d1.data(), &error));
    CHECK(bootstrap_distribution(data, interquartile_mean, 500, 11, d2.data(), &error));
    CHECK(bootstrap_distribution(data, interquartile_mean, 500, 12, d3.data(), &error));
    CHECK(d1 == d2);
    CHECK(d1 != d3);

    // the IQM bootstrap percentile interval against the exact bootstrap distribution: all 4^4
    // equally likely resamples of 4 values enumerated; 2000 draws put the empirical 2.5% and 97.5%
    // quantiles within the exact quantiles at p -/+ 0.012 (about 3.5 standard errors)
    {
        const std::vector<double> x = {0.2, 0.5, 0.6, 1.0};
        std::vector<std::pair<double, double>> atoms;
        for (int a = 0; a < 4; ++a)
            for (int b = 0; b < 4; ++b)
                for (int c = 0; c < 4; ++c)
                    for (int d = 0; d < 4; ++d) {
                        std::vector<double> r = {x[a], x[b], x[c], x[d]};
                        std::sort(r.begin(), r.end());
                        atoms.push_back({0.5 * (r[1] + r[2]), 1.0 / 256});   // middle two of four
                    }
        CHECK(stratified_bootstrap({x}, interquartile_mean, 2000, 0.95, 3, &ci, &error));
        CHECK_NEAR(ci.estimate, 0.55, 1e-15);
        CHECK(ci.lo >= exact_quantile(atoms, 0.025 - 0.012) - 1e-12);
        CHECK(ci.lo <= exact_quantile(atoms, 0.025 + 0.012) + 1e-12);
        CHECK(ci.hi >= exact_quantile(atoms, 0.975 - 0.012) - 1e-12);
        CHECK(ci.hi <= exact_quantile(atoms, 0.975 + 0.012) + 1e-12);
    }

    // stratification: with the mean as statistic, the bootstrap variance is
    // sum_k (n_k / N)^2 s_k^2 / n_k (s_k^2 the population variance of stratum k), which leaves out
    // the spread between the strata; an unstratified bootstrap of the pooled values would include it
    {
        const std::vector<double> a = {0.0, 0.1, 0.2, 0.3}, b = {0.8, 0.9, 1.0, 0.7, 0.6, 0.95};
        const auto pop_var = [](const std::vector<double>& v) {
            double m = 0, s = 0;
            for (double x : v) m += x;
            m /= double(v.size());
            for (double x : v) s += (x - m) * (x - m);
            return s / double(v.size());
        };
        const double N = 10;
        const double stratified_var = (4 / N) * (4 / N) * pop_var(a) / 4 + (6 / N) * (6 / N) * pop_var(b) / 6;
        std::vector<double> pooled = a;
        pooled.insert(pooled.end(), b.begin(), b.end());
        const double pooled_var = pop_var(pooled) / N;
        CHECK(pooled_var > 5 * stratified_var);   // the two must be told apart

        const int R = 20000;
        std::vector<double> dist(R);
        CHECK(bootstrap_distribution({a, b}, sample_mean, R, 5, dist.data(), &error));
        double m = 0, v = 0;
        for (double x : dist) m += x;
        m /= R;
        for (double x : dist) v += (x - m) * (x - m);
        v /= R - 1;
        // the mean of resampled means is the pooled mean; the variance within 6% (its standard
        // error at 20000 resamples is about 1%)
        CHECK_NEAR(m, 0.555, 4 * std::sqrt(stratified_var / R));
        CHECK_NEAR(v, stratified_var, 0.06 * stratified_var);
        std::vector<double> flat(R);
        CHECK(bootstrap_distribution({pooled}, sample_mean, R, 5, flat.data(), &error));
        double fm = 0, fv = 0;
        for (double x : flat) fm += x;
        fm /= R;
        for (double x : flat) fv += (x - fm) * (x - fm);
        fv /= R - 1;
        CHECK_NEAR(fv, pooled_var, 0.06 * pooled_var);
    }
    return 0;
}
