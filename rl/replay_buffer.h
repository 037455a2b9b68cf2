// Replay buffers of the two levels (spec algorithm.md §1): fixed-capacity rings of transitions.
// add copies one transition into the next slot (overwriting the oldest once full); sample draws
// B indices uniformly from the filled part (rng->below(size), in order) and gathers those rows
// into a batch sized once by make_batch. Nothing is allocated by add or sample; the storage is
// allocated once by the constructor and its pages are only touched as the ring fills.
//
//   LowReplayBuffer low(200000, 30, 2, 8);
//   low.add(s, g, a, r, s2, g2, done);            // s, s2 (30) with x,y zeroed; g, g2 (2); a (8)
//   LowBatch batch = low.make_batch(128);
//   low.sample(128, &rng, &batch);                // batch.x (128 x 32) = [s | g], ...
//   TensorFileWriter w; low.save(&w, "replay/low");
//   TensorFile f; ... low.load(f, "replay/low", &err);   // false with a message on mismatch
//
// Both buffers store their fields in a ReplayRing: one (capacity x width) float array per
// field, the write position and the filled size. Saving writes, under a prefix,
//   <prefix>/ring     i64 (3)           capacity, position, size
//   <prefix>/widths   i64 (fields)      the width of every field, in order
//   <prefix>/<field>  f32 (size x width) rows [0, size) of each field
// and loading checks that capacity and widths match this buffer before changing anything.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "core/matrix.h"
#include "core/rng.h"
#include "core/tensor_file.h"

// the storage shared by both buffers: named fields of fixed width, one row per slot
class ReplayRing {
public:
    ReplayRing() = default;
    // capacity > 0; one field per name with its width (> 0). Throws std::runtime_error on bad
    // sizes.
    ReplayRing(int capacity, const std::vector<std::string>& names, const std::vector<int>& widths);

    int capacity() const { return capacity_; }
    int size() const { return size_; }           // filled slots, at most capacity
    int position() const { return position_; }   // the slot the next add writes
    int field_count() const { return int(widths_.size()); }
    int width(int field) const { return widths_[size_t(field)]; }

    // the row of field in the slot being written (position); commit() then moves on
    float* slot(int field) { return field_row(field, position_); }
    void commit();

    // draws B indices (B x 1) uniformly from [0, size), size > 0, in order
    void draw_indices(int B, Rng* rng, int* index) const;
    // dst (B x width(field)) = rows index[0..B) of field
    void gather(int field, const int* index, int B, float* dst) const;

    void save(TensorFileWriter* writer, const std::string& prefix) const;
    bool load(const TensorFile& file, const std::string& prefix, std::string* error);

private:
    float* field_row(int field, int slot) const {
        return data_[size_t(field)].get() + size_t(slot) * size_t(widths_[size_t(field)]);
    }

    int capacity_ = 0;
    int position_ = 0;
    int size_ = 0;
    std::vector<std::string> names_;
    std::vector<int> widths_;
    std::vector<std::unique_ptr<float[]>> data_;   // per field: (capacity x width)
};

// a sampled batch of controller transitions, sized once for max_batch rows
struct LowBatch {
    int size = 0;                // rows filled by the last sample
    std::vector<int> index;      // (max_batch) the slots sampled
    Mat x;                       // (max_batch x (state_dim + goal_dim)) [s | g]
    Mat a;                       // (max_batch x action_dim)
    std::vector<float> r;        // (max_batch) intrinsic reward
    Mat x2;                      // (max_batch x (state_dim + goal_dim)) [s' | g']
    std::vector<float> done;     // (max_batch) 1 or 0
};

// controller transitions: the controller's input state (x,y already zeroed by the caller), its
// subgoal, action, intrinsic reward, next state, next subgoal and done flag. Each input is
// stored as one row [s | g], the layout Td3 reads.
class LowReplayBuffer {
public:
    LowReplayBuffer(int capacity, int state_dim, int goal_dim, int action_dim);

    int capacity() const { return ring_.capacity(); }
    int size() const { return ring_.size(); }
    int position() const { return ring_.position(); }
    int state_dim() const { return state_dim_; }
    int goal_dim() const { return goal_dim_; }
    int action_dim() const { return action_dim_; }

    // s, s2 (state_dim), g, g2 (goal_dim), a (action_dim)
    void add(const float* s, const float* g, const float* a, float r, const float* s2,
             const float* g2, bool done);

    LowBatch make_batch(int max_batch) const;
    // B <= the batch's max_batch rows, size() > 0
    void sample(int B, Rng* rng, LowBatch* batch) const;

    void save(TensorFileWriter* writer, const std::string& prefix) const { ring_.save(writer, prefix); }
    bool load(const TensorFile& file, const std::string& prefix, std::string* error) {
        return ring_.load(file, prefix, error);
    }

private:
    int state_dim_, goal_dim_, action_dim_;
    ReplayRing ring_;
};

// a sampled batch of manager transitions, sized once for max_batch rows
struct HighBatch {
    int size = 0;                // rows filled by the last sample
    std::vector<int> index;      // (max_batch) the slots sampled
    Mat state;                   // (max_batch x state_dim) s_t, the raw observation
    Mat goal;                    // (max_batch x goal_dim) the final goal
    Mat subgoal;                 // (max_batch x subgoal_dim) the subgoal given at t
    std::vector<float> reward;   // (max_batch) the scaled sum of env rewards over the segment
    Mat next_state;              // (max_batch x state_dim) s_{t+c}
    std::vector<float> done;     // (max_batch) 1 or 0
    Mat states;                  // (max_batch x c*state_dim) per row: s_t .. s_{t+c-1}
    Mat actions;                 // (max_batch x c*action_dim) per row: a_t .. a_{t+c-1}
};

// manager transitions with their low-level segment (for the HIRO off-policy correction)
class HighReplayBuffer {
public:
    // c: the manager period, the length of a segment
    HighReplayBuffer(int capacity, int state_dim, int goal_dim, int subgoal_dim, int action_dim,
                     int c);

    int capacity() const { return ring_.capacity(); }
    int size() const { return ring_.size(); }
    int position() const { return ring_.position(); }
    int state_dim() const { return state_dim_; }
    int goal_dim() const { return goal_dim_; }
    int subgoal_dim() const { return subgoal_dim_; }
    int action_dim() const { return action_dim_; }
    int segment_length() const { return c_; }

    // s, s2 (state_dim), goal (goal_dim), subgoal (subgoal_dim), states (c x state_dim),
    // actions (c x action_dim); reward already scaled by the caller
    void add(const float* s, const float* goal, const float* subgoal, float reward,
             const float* s2, bool done, const float* states, const float* actions);

    HighBatch make_batch(int max_batch) const;
    // B <= the batch's max_batch rows, size() > 0
    void sample(int B, Rng* rng, HighBatch* batch) const;

    void save(TensorFileWriter* writer, const std::string& prefix) const { ring_.save(writer, prefix); }
    bool load(const TensorFile& file, const std::string& prefix, std::string* error) {
        return ring_.load(file, prefix, error);
    }

private:
    int state_dim_, goal_dim_, subgoal_dim_, action_dim_, c_;
    ReplayRing ring_;
};
