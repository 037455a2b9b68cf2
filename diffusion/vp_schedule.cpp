#include "diffusion/vp_schedule.h"

#include <cassert>
#include <cmath>

VpSchedule::VpSchedule(int n) : steps(n) {
    assert(n >= 1);
    const size_t count = size_t(n);
    for (std::vector<float>* v :
         {&alpha, &beta, &alpha_bar, &alpha_bar_prev, &posterior_variance, &posterior_std,
          &posterior_c1, &posterior_c2, &sqrt_recip_alpha_bar, &sqrt_recipm1_alpha_bar,
          &sqrt_alpha_bar, &sqrt_one_minus_alpha_bar})
        v->assign(count, 0.0f);
    const double N = double(n);
    double abar = 1.0;
    for (int i = 0; i < n; ++i) {
        // step t = i + 1 of the spec's formula, in double
        const double t = double(i + 1);
        const double a = std::exp(-0.1 / N - 0.5 * (10.0 - 0.1) * (2.0 * t - 1.0) / (N * N));
        const double b = 1.0 - a;
        const double abar_prev = abar;
        abar *= a;
        const double post_var = b * (1.0 - abar_prev) / (1.0 - abar);
        alpha[i] = float(a);
        beta[i] = float(b);
        alpha_bar[i] = float(abar);
        alpha_bar_prev[i] = float(abar_prev);
        posterior_variance[i] = float(post_var);
        posterior_std[i] = float(std::sqrt(post_var));
        posterior_c1[i] = float(b * std::sqrt(abar_prev) / (1.0 - abar));
        posterior_c2[i] = float((1.0 - abar_prev) * std::sqrt(a) / (1.0 - abar));
        sqrt_recip_alpha_bar[i] = float(std::sqrt(1.0 / abar));
        sqrt_recipm1_alpha_bar[i] = float(std::sqrt(1.0 / abar - 1.0));
        sqrt_alpha_bar[i] = float(std::sqrt(abar));
        sqrt_one_minus_alpha_bar[i] = float(std::sqrt(1.0 - abar));
    }
}
