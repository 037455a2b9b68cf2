#include "rl/replay_buffer.h"

#include <cassert>
#include <cstdint>
#include <cstring>
#include <stdexcept>

namespace {

void copy_floats(float* dst, const float* src, int n) {
    std::memcpy(dst, src, size_t(n) * sizeof(float));
}

// "[x 5, a 2, ...]": widths named by the fields when there is one per field
std::string width_list(const std::vector<int64_t>& widths, const std::vector<std::string>& names) {
    std::string s = "[";
    for (size_t i = 0; i < widths.size(); ++i) {
        if (i) s += ", ";
        if (widths.size() == names.size()) s += names[i] + " ";
        s += std::to_string(widths[i]);
    }
    return s + "]";
}

bool fail(std::string* error, const std::string& message) {
    if (error) *error = message;
    return false;
}

}  // namespace

// ---- ReplayRing

ReplayRing::ReplayRing(int capacity, const std::vector<std::string>& names,
                       const std::vector<int>& widths)
    : capacity_(capacity), names_(names), widths_(widths) {
    if (capacity <= 0)
        throw std::runtime_error("replay buffer: capacity must be positive, got " +
                                 std::to_string(capacity));
    if (names.size() != widths.size())
        throw std::runtime_error("replay buffer: one width per field is needed");
    for (size_t f = 0; f < widths.size(); ++f) {
        if (widths[f] <= 0)
            throw std::runtime_error("replay buffer: field '" + names[f] +
                                     "' must have a positive width, got " +
                                     std::to_string(widths[f]));
        // uninitialised on purpose: the pages are only touched as slots are written
        data_.emplace_back(new float[size_t(capacity) * size_t(widths[f])]);
    }
}

void ReplayRing::commit() {
    position_ = position_ + 1 == capacity_ ? 0 : position_ + 1;
    if (size_ < capacity_) ++size_;
}

void ReplayRing::draw_indices(int B, Rng* rng, int* index) const {
    assert(size_ > 0);
    for (int b = 0; b < B; ++b) index[b] = int(rng->below(uint64_t(size_)));
}

void ReplayRing::gather(int field, const int* index, int B, float* dst) const {
    const int w = width(field);
    for (int b = 0; b < B; ++b) copy_floats(dst + size_t(b) * size_t(w), field_row(field, index[b]), w);
}

void ReplayRing::save(TensorFileWriter* writer, const std::string& prefix) const {
    const int64_t ring[3] = {capacity_, position_, size_};
    writer->add_i64(prefix + "/ring", ring, {3});
    std::vector<int64_t> widths(widths_.begin(), widths_.end());
    writer->add_i64(prefix + "/widths", widths.data(), {uint64_t(widths.size())});
    // rows [0, size) are the filled part, before and after the ring wraps
    for (int f = 0; f < field_count(); ++f)
        writer->add_f32(prefix + "/" + names_[size_t(f)], data_[size_t(f)].get(),
                        {uint64_t(size_), uint64_t(widths_[size_t(f)])});
}

bool ReplayRing::load(const TensorFile& file, const std::string& prefix, std::string* error) {
    // the layout: same capacity and field widths as this buffer
    int64_t ring[3];
    std::string why;
    if (!file.read_i64(prefix + "/ring", ring, {3}, &why))
        return fail(error, "replay buffer '" + prefix + "': " + why);
    std::vector<int64_t> mine(widths_.begin(), widths_.end());
    const TensorEntry* w = file.find(prefix + "/widths");
    std::vector<int64_t> theirs(w && w->shape.size() == 1 ? size_t(w->shape[0]) : 0);
    if (!w || !file.read_i64(prefix + "/widths", theirs.data(), {uint64_t(theirs.size())}, &why))
        return fail(error, "replay buffer '" + prefix + "': " +
                               (w ? why : "missing entry '" + prefix + "/widths'"));
    if (ring[0] != capacity_ || theirs != mine)
        return fail(error, "replay buffer '" + prefix + "': the file holds capacity " +
                               std::to_string(ring[0]) + " with field widths " +
                               width_list(theirs, names_) + ", this buffer has capacity " +
                               std::to_string(capacity_) + " with field widths " +
                               width_list(mine, names_));
    if (ring[2] < 0 || ring[2] > capacity_ || ring[1] < 0 || ring[1] >= capacity_ ||
        (ring[2] < capacity_ && ring[1] != ring[2]))
        return fail(error, "replay buffer '" + prefix + "': inconsistent position " +
                               std::to_string(ring[1]) + " and size " + std::to_string(ring[2]) +
                               " for capacity " + std::to_string(capacity_));
    const int size = int(ring[2]);
    // every field present with its shape before anything is written
    for (int f = 0; f < field_count(); ++f) {
        const std::string name = prefix + "/" + names_[size_t(f)];
        const TensorEntry* e = file.find(name);
        const std::vector<uint64_t> shape = {uint64_t(size), uint64_t(widths_[size_t(f)])};
        if (!e) return fail(error, "replay buffer '" + prefix + "': missing entry '" + name + "'");
        if (e->dtype != DType::f32 || e->shape != shape)
            return fail(error, "replay buffer '" + prefix + "': entry '" + name +
                                   "' is not f32 (" + std::to_string(size) + " x " +
                                   std::to_string(widths_[size_t(f)]) + ")");
    }
    for (int f = 0; f < field_count(); ++f)
        file.read_f32(prefix + "/" + names_[size_t(f)], data_[size_t(f)].get(),
                      {uint64_t(size), uint64_t(widths_[size_t(f)])}, nullptr);
    position_ = int(ring[1]);
    size_ = size;
    return true;
}

// ---- LowReplayBuffer

namespace {
enum LowField { kLowX, kLowA, kLowR, kLowX2, kLowDone };
}

LowReplayBuffer::LowReplayBuffer(int capacity, int state_dim, int goal_dim, int action_dim)
    : state_dim_(state_dim), goal_dim_(goal_dim), action_dim_(action_dim),
      ring_(capacity, {"x", "a", "r", "x2", "done"},
            {state_dim + goal_dim, action_dim, 1, state_dim + goal_dim, 1}) {
    if (state_dim <= 0 || goal_dim <= 0 || action_dim <= 0)
        throw std::runtime_error("LowReplayBuffer: state, goal and action sizes must be positive");
}

void LowReplayBuffer::add(const float* s, const float* g, const float* a, float r,
                          const float* s2, const float* g2, bool done) {
    float* x = ring_.slot(kLowX);
    copy_floats(x, s, state_dim_);
    copy_floats(x + state_dim_, g, goal_dim_);
    float* x2 = ring_.slot(kLowX2);
    copy_floats(x2, s2, state_dim_);
    copy_floats(x2 + state_dim_, g2, goal_dim_);
    copy_floats(ring_.slot(kLowA), a, action_dim_);
    *ring_.slot(kLowR) = r;
    *ring_.slot(kLowDone) = done ? 1.0f : 0.0f;
    ring_.commit();
}

LowBatch LowReplayBuffer::make_batch(int max_batch) const {
    LowBatch b;
    b.index.assign(size_t(max_batch), 0);
    b.x.resize(max_batch, state_dim_ + goal_dim_);
    b.a.resize(max_batch, action_dim_);
    b.r.assign(size_t(max_batch), 0.0f);
    b.x2.resize(max_batch, state_dim_ + goal_dim_);
    b.done.assign(size_t(max_batch), 0.0f);
    return b;
}

void LowReplayBuffer::sample(int B, Rng* rng, LowBatch* batch) const {
    assert(B <= int(batch->index.size()));
    ring_.draw_indices(B, rng, batch->index.data());
    const int* idx = batch->index.data();
    ring_.gather(kLowX, idx, B, batch->x.data());
    ring_.gather(kLowA, idx, B, batch->a.data());
    ring_.gather(kLowR, idx, B, batch->r.data());
    ring_.gather(kLowX2, idx, B, batch->x2.data());
    ring_.gather(kLowDone, idx, B, batch->done.data());
    batch->size = B;
}

// ---- HighReplayBuffer

namespace {
enum HighField { kHighState, kHighGoal, kHighSubgoal, kHighReward, kHighNext, kHighDone,
                 kHighStates, kHighActions };
}

HighReplayBuffer::HighReplayBuffer(int capacity, int state_dim, int goal_dim, int subgoal_dim,
                                   int action_dim, int c)
    : state_dim_(state_dim), goal_dim_(goal_dim), subgoal_dim_(subgoal_dim),
      action_dim_(action_dim), c_(c),
      ring_(capacity,
            {"state", "goal", "subgoal", "reward", "next_state", "done", "states", "actions"},
            {state_dim, goal_dim, subgoal_dim, 1, state_dim, 1, c * state_dim, c * action_dim}) {
    if (state_dim <= 0 || goal_dim <= 0 || subgoal_dim <= 0 || action_dim <= 0 || c <= 0)
        throw std::runtime_error(
            "HighReplayBuffer: state, goal, subgoal and action sizes and c must be positive");
}

void HighReplayBuffer::add(const float* s, const float* goal, const float* subgoal, float reward,
                           const float* s2, bool done, const float* states,
                           const float* actions) {
    copy_floats(ring_.slot(kHighState), s, state_dim_);
    copy_floats(ring_.slot(kHighGoal), goal, goal_dim_);
    copy_floats(ring_.slot(kHighSubgoal), subgoal, subgoal_dim_);
    *ring_.slot(kHighReward) = reward;
    copy_floats(ring_.slot(kHighNext), s2, state_dim_);
    *ring_.slot(kHighDone) = done ? 1.0f : 0.0f;
    copy_floats(ring_.slot(kHighStates), states, c_ * state_dim_);
    copy_floats(ring_.slot(kHighActions), actions, c_ * action_dim_);
    ring_.commit();
}

HighBatch HighReplayBuffer::make_batch(int max_batch) const {
    HighBatch b;
    b.index.assign(size_t(max_batch), 0);
    b.state.resize(max_batch, state_dim_);
    b.goal.resize(max_batch, goal_dim_);
    b.subgoal.resize(max_batch, subgoal_dim_);
    b.reward.assign(size_t(max_batch), 0.0f);
    b.next_state.resize(max_batch, state_dim_);
    b.done.assign(size_t(max_batch), 0.0f);
    b.states.resize(max_batch, c_ * state_dim_);
    b.actions.resize(max_batch, c_ * action_dim_);
    return b;
}

void HighReplayBuffer::sample(int B, Rng* rng, HighBatch* batch) const {
    assert(B <= int(batch->index.size()));
    ring_.draw_indices(B, rng, batch->index.data());
    const int* idx = batch->index.data();
    ring_.gather(kHighState, idx, B, batch->state.data());
    ring_.gather(kHighGoal, idx, B, batch->goal.data());
    ring_.gather(kHighSubgoal, idx, B, batch->subgoal.data());
    ring_.gather(kHighReward, idx, B, batch->reward.data());
    ring_.gather(kHighNext, idx, B, batch->next_state.data());
    ring_.gather(kHighDone, idx, B, batch->done.data());
    ring_.gather(kHighStates, idx, B, batch->states.data());
    ring_.gather(kHighActions, idx, B, batch->actions.data());
    batch->size = B;
}
