// A one-line progress bar on stderr for long runs: step, rate, ETA and a status text, redrawn
// at most a few times a second. Silent when stderr is not a terminal (logs, CI, sweeps).
//
//   ProgressBar bar(total_steps, first_step);
//   for (...) { bar.update(step, "eval 0.40"); }
//   bar.finish();
#pragma once
#include <cstdint>
#include <string>

class ProgressBar {
public:
    // total: the step count at 100%; start: the step the run (or its resumption) begins at
    ProgressBar(int64_t total, int64_t start);
    ~ProgressBar();

    bool enabled() const { return enabled_; }
    void update(int64_t step, const std::string& status);   // redraws when due
    void finish();                                           // ends the line

    // steps per second since start, over the wall clock
    double rate(int64_t step) const;

private:
    void draw(int64_t step, const std::string& status);

    int64_t total_, start_;
    double t_start_, t_last_draw_ = -1;
    bool enabled_, drawn_ = false;
};
