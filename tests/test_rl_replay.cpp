// Replay buffers: what add stores and sample gathers (every field of a row from the same
// transition, the indices drawn as rng->below(size)), the ring wrapping over the oldest slots,
// uniform sampling, save/load round trips (filled and wrapped) that continue identically, and
// loads of mismatched files that fail with a clear message and change nothing.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/rng.h"
#include "core/tensor_file.h"
#include "rl/replay_buffer.h"
#include "tests/check.h"

namespace {

constexpr int S = 3, G = 2, A = 2, C = 4;

// the values of transition n: field f, entry j -> n + 0.01 (10 f + j); so every value names its
// transition, its field and its entry
float value(int n, int field, int j) { return float(n) + 0.01f * float(10 * field + j); }

std::vector<float> values(int n, int field, int count) {
    std::vector<float> v(static_cast<size_t>(count));
    for (int j = 0; j < count; ++j) v[size_t(j)] = value(n, field, j);
    return v;
}

void add_low(LowReplayBuffer* buf, int n) {
    buf->add(values(n, 0, S).data(), values(n, 1, G).data(), values(n, 2, A).data(), value(n, 3, 0),
             values(n, 4, S).data(), values(n, 5, G).data(), n % 2 == 1);
}

void add_high(HighReplayBuffer* buf, int n) {
    buf->add(values(n, 0, S).data(), values(n, 1, G).data(), values(n, 2, G).data(), value(n, 3, 0),
             values(n, 4, S).data(), n % 2 == 1, values(n, 5, C * S).data(), values(n, 6, C * A).data());
}

// the transition a stored value belongs to
int transition_of(float v) { return int(std::floor(v + 1e-3f)); }

// row b of a low batch holds transition n, field by field
void check_low_row(const LowBatch& batch, int b, int n) {
    for (int j = 0; j < S; ++j) CHECK(batch.x(b, j) == value(n, 0, j));
    for (int j = 0; j < G; ++j) CHECK(batch.x(b, S + j) == value(n, 1, j));
    for (int j = 0; j < A; ++j) CHECK(batch.a(b, j) == value(n, 2, j));
    CHECK(batch.r[size_t(b)] == value(n, 3, 0));
    for (int j = 0; j < S; ++j) CHECK(batch.x2(b, j) == value(n, 4, j));
    for (int j = 0; j < G; ++j) CHECK(batch.x2(b, S + j) == value(n, 5, j));
    CHECK(batch.done[size_t(b)] == (n % 2 == 1 ? 1.0f : 0.0f));
}

void check_high_row(const HighBatch& batch, int b, int n) {
    for (int j = 0; j < S; ++j) CHECK(batch.state(b, j) == value(n, 0, j));
    for (int j = 0; j < G; ++j) CHECK(batch.goal(b, j) == value(n, 1, j));
    for (int j = 0; j < G; ++j) CHECK(batch.subgoal(b, j) == value(n, 2, j));
    CHECK(batch.reward[size_t(b)] == value(n, 3, 0));
    for (int j = 0; j < S; ++j) CHECK(batch.next_state(b, j) == value(n, 4, j));
    CHECK(batch.done[size_t(b)] == (n % 2 == 1 ? 1.0f : 0.0f));
    for (int j = 0; j < C * S; ++j) CHECK(batch.states(b, j) == value(n, 5, j));
    for (int j = 0; j < C * A; ++j) CHECK(batch.actions(b, j) == value(n, 6, j));
}

void low_buffer() {
    LowReplayBuffer buf(5, S, G, A);
    CHECK(buf.size() == 0 && buf.position() == 0 && buf.capacity() == 5);
    for (int n = 0; n < 3; ++n) add_low(&buf, n);
    CHECK(buf.size() == 3 && buf.position() == 3);

    // the indices are rng->below(size) in order, each row the whole transition of its slot
    LowBatch batch = buf.make_batch(16);
    Rng rng(1), replay(1);
    buf.sample(16, &rng, &batch);
    CHECK(batch.size == 16);
    for (int b = 0; b < 16; ++b) {
        CHECK(batch.index[size_t(b)] == int(replay.below(3)));
        check_low_row(batch, b, batch.index[size_t(b)]);
    }
    // a smaller batch than the batch was sized for
    buf.sample(4, &rng, &batch);
    CHECK(batch.size == 4);
    for (int b = 0; b < 4; ++b) check_low_row(batch, b, batch.index[size_t(b)]);

    // wrap-around: 7 transitions in 5 slots; slots 0, 1 now hold 5, 6, slots 2..4 hold 2..4
    for (int n = 3; n < 7; ++n) add_low(&buf, n);
    CHECK(buf.size() == 5 && buf.position() == 2);
    std::vector<int> count(5, 0);
    const int draws = 20000;
    for (int rep = 0; rep < draws / 16; ++rep) {
        buf.sample(16, &rng, &batch);
        for (int b = 0; b < 16; ++b) {
            const int slot = batch.index[size_t(b)];
            const int n = transition_of(batch.x(b, 0));
            CHECK(n == (slot < 2 ? slot + 5 : slot));
            check_low_row(batch, b, n);
            count[size_t(slot)] += 1;
        }
    }
    // uniform: each slot 4000 +- 200 (about 3.5 standard deviations of a binomial)
    for (int c : count) CHECK(std::abs(c - draws / 5) <= 200);

    // round trip of the wrapped buffer; the copy samples and continues identically
    TensorFileWriter w;
    buf.save(&w, "replay/low");
    const std::vector<uint8_t> bytes = w.serialize();
    TensorFile f;
    std::string err;
    CHECK(f.parse(bytes.data(), bytes.size(), &err));
    LowReplayBuffer copy(5, S, G, A);
    CHECK(copy.load(f, "replay/low", &err));
    CHECK(copy.size() == 5 && copy.position() == 2);
    LowBatch batch2 = copy.make_batch(16);
    Rng r1(9), r2(9);
    add_low(&buf, 7);
    add_low(&copy, 7);
    buf.sample(16, &r1, &batch);
    copy.sample(16, &r2, &batch2);
    for (int b = 0; b < 16; ++b) {
        CHECK(batch.index[size_t(b)] == batch2.index[size_t(b)]);
        check_low_row(batch2, b, transition_of(batch.x(b, 0)));
    }

    // a partly filled buffer round-trips too: only its filled rows are stored
    LowReplayBuffer part(5, S, G, A);
    add_low(&part, 0);
    add_low(&part, 1);
    TensorFileWriter wp;
    part.save(&wp, "p");
    const std::vector<uint8_t> part_bytes = wp.serialize();
    TensorFile fp;
    CHECK(fp.parse(part_bytes.data(), part_bytes.size(), &err));
    CHECK(fp.find("p/x") && fp.find("p/x")->shape == std::vector<uint64_t>({2, S + G}));
    LowReplayBuffer part_copy(5, S, G, A);
    CHECK(part_copy.load(fp, "p", &err));
    CHECK(part_copy.size() == 2 && part_copy.position() == 2);

    // mismatches: capacity, a field width, a missing prefix; the buffer is left as it was
    LowReplayBuffer small(4, S, G, A);
    add_low(&small, 0);
    err.clear();
    CHECK(!small.load(f, "replay/low", &err));
    std::printf("capacity mismatch: %s\n", err.c_str());
    CHECK(err.find("capacity 5") != std::string::npos && err.find("capacity 4") != std::string::npos);
    CHECK(small.size() == 1 && small.position() == 1);
    LowReplayBuffer wide(5, S, G + 1, A);
    err.clear();
    CHECK(!wide.load(f, "replay/low", &err));
    std::printf("width mismatch: %s\n", err.c_str());
    CHECK(err.find("widths") != std::string::npos && wide.size() == 0);
    err.clear();
    CHECK(!copy.load(f, "replay/high", &err) && !err.empty());
    CHECK(copy.size() == 5 && copy.position() == 3);
}

void high_buffer() {
    HighReplayBuffer buf(3, S, G, G, A, C);
    for (int n = 0; n < 5; ++n) add_high(&buf, n);   // slots 0, 1 hold 3, 4; slot 2 holds 2
    CHECK(buf.size() == 3 && buf.position() == 2);
    HighBatch batch = buf.make_batch(8);
    Rng rng(2), replay(2);
    buf.sample(8, &rng, &batch);
    for (int b = 0; b < 8; ++b) {
        const int slot = batch.index[size_t(b)];
        CHECK(slot == int(replay.below(3)));
        check_high_row(batch, b, slot < 2 ? slot + 3 : slot);
    }

    // round trip
    TensorFileWriter w;
    buf.save(&w, "replay/high");
    const std::vector<uint8_t> bytes = w.serialize();
    TensorFile f;
    std::string err;
    CHECK(f.parse(bytes.data(), bytes.size(), &err));
    HighReplayBuffer copy(3, S, G, G, A, C);
    CHECK(copy.load(f, "replay/high", &err));
    CHECK(copy.size() == 3 && copy.position() == 2);
    Rng r2(2);
    HighBatch batch2 = copy.make_batch(8);
    copy.sample(8, &r2, &batch2);
    for (int b = 0; b < 8; ++b) {
        const int slot = batch2.index[size_t(b)];
        check_high_row(batch2, b, slot < 2 ? slot + 3 : slot);
    }

    // another segment length does not load
    HighReplayBuffer other(3, S, G, G, A, C + 1);
    err.clear();
    CHECK(!other.load(f, "replay/high", &err));
    std::printf("segment mismatch: %s\n", err.c_str());
    CHECK(!err.empty() && other.size() == 0);
    // nor does a file whose ring entry is inconsistent
    TensorFileWriter bad;
    const int64_t ring[3] = {3, 1, 2};   // not full, but position != size
    bad.add_i64("h/ring", ring, {3});
    const int64_t widths[8] = {S, G, G, 1, S, 1, C * S, C * A};
    bad.add_i64("h/widths", widths, {8});
    const std::vector<uint8_t> bad_bytes = bad.serialize();
    TensorFile fb;
    CHECK(fb.parse(bad_bytes.data(), bad_bytes.size(), &err));
    err.clear();
    CHECK(!copy.load(fb, "h", &err));
    std::printf("inconsistent ring: %s\n", err.c_str());
    CHECK(err.find("inconsistent") != std::string::npos && copy.size() == 3);
}

}  // namespace

int main() {
    low_buffer();
    high_buffer();
    std::printf("test_rl_replay: ok\n");
    return 0;
}
