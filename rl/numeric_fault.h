// A NaN or an infinity in training (a loss, a Q value, an observation, an action, a subgoal, a
// checkpoint entry). The trainer throws it at the first episode end that sees one, before any
// checkpoint of the diverged state is written, so the run folder keeps its last good checkpoint
// and CSV rows up to it; the message names what went wrong, the step and the episode.
#pragma once
#include <cmath>
#include <stdexcept>
#include <string>

struct NumericFault : std::runtime_error {
    explicit NumericFault(const std::string& what) : std::runtime_error(what) {}
};

// true if every one of the n values is finite
inline bool all_finite(const float* values, int n) {
    for (int i = 0; i < n; ++i)
        if (!std::isfinite(values[i])) return false;
    return true;
}
