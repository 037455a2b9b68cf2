#include "rl/progress_bar.h"

#include <cstdio>
#include <unistd.h>

#include "core/clock.h"

namespace {

std::string format_duration(double seconds) {
    if (!(seconds >= 0) || seconds > 1e8) return "--";
    const long s = long(seconds + 0.5);
    char buf[32];
    if (s >= 3600) std::snprintf(buf, sizeof buf, "%ldh%02ldm", s / 3600, (s / 60) % 60);
    else if (s >= 60) std::snprintf(buf, sizeof buf, "%ldm%02lds", s / 60, s % 60);
    else std::snprintf(buf, sizeof buf, "%lds", s);
    return buf;
}

}  // namespace

ProgressBar::ProgressBar(int64_t total, int64_t start)
    : total_(total), start_(start), t_start_(now_seconds()), enabled_(isatty(2) != 0) {}

ProgressBar::~ProgressBar() { finish(); }

double ProgressBar::rate(int64_t step) const {
    const double dt = now_seconds() - t_start_;
    return dt > 0 ? double(step - start_) / dt : 0.0;
}

void ProgressBar::update(int64_t step, const std::string& status) {
    if (!enabled_) return;
    const double t = now_seconds();
    if (t_last_draw_ >= 0 && t - t_last_draw_ < 0.25 && step < total_) return;
    t_last_draw_ = t;
    draw(step, status);
}

void ProgressBar::draw(int64_t step, const std::string& status) {
    const int width = 24;
    const double frac = total_ > 0 ? double(step) / double(total_) : 1.0;
    const int filled = int(frac * width + 0.5);
    std::string bar(size_t(filled > width ? width : filled), '#');
    bar.resize(width, '.');
    const double r = rate(step);
    const double eta = r > 0 ? double(total_ - step) / r : -1;
    std::fprintf(stderr, "\r[%s] %lld/%lld steps  %.0f steps/s  ETA %s  %s\033[K", bar.c_str(),
                 (long long)step, (long long)total_, r, format_duration(eta).c_str(), status.c_str());
    std::fflush(stderr);
    drawn_ = true;
}

void ProgressBar::finish() {
    if (enabled_ && drawn_) {
        std::fputc('\n', stderr);
        drawn_ = false;
    }
}
