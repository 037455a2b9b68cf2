#include "env/task_state.h"

#include <cstring>

namespace {

constexpr char magic[8] = {'T', 'A', 'S', 'K', 'S', 'T', 'A', 'T'};
constexpr uint32_t version = 1;

template <typename T>
void put(std::vector<uint8_t>& out, const T* values, size_t count) {
    const uint8_t* p = reinterpret_cast<const uint8_t*>(values);
    out.insert(out.end(), p, p + sizeof(T) * count);
}

template <typename T>
void put_one(std::vector<uint8_t>& out, T value) {
    put(out, &value, 1);
}

// reads from a byte range, remembering the first shortfall
struct Reader {
    const uint8_t* p;
    size_t left;
    bool ok = true;

    template <typename T>
    void get(T* values, size_t count) {
        const size_t n = sizeof(T) * count;
        if (!ok || n > left) {
            ok = false;
            return;
        }
        if (n) std::memcpy(values, p, n);   // values may be null when count is 0
        p += n;
        left -= n;
    }
    template <typename T>
    void get_vector(std::vector<T>* v, uint32_t count) {
        if (!ok || size_t(count) * sizeof(T) > left) {
            ok = false;
            return;
        }
        v->resize(count);
        get(v->data(), count);
    }
};

}  // namespace

std::vector<uint8_t> task_state_to_bytes(const TaskState& s) {
    std::vector<uint8_t> out;
    put(out, magic, sizeof magic);
    put_one(out, version);
    put_one(out, uint32_t(s.qpos.size()));
    put_one(out, uint32_t(s.qvel.size()));
    put_one(out, uint32_t(s.act.size()));
    put_one(out, uint32_t(s.qacc_warmstart.size()));
    put_one(out, uint32_t(s.desired_goal.size()));
    put(out, s.qpos.data(), s.qpos.size());
    put(out, s.qvel.data(), s.qvel.size());
    put(out, s.act.data(), s.act.size());
    put(out, s.qacc_warmstart.data(), s.qacc_warmstart.size());
    put(out, s.desired_goal.data(), s.desired_goal.size());
    put_one(out, s.time);
    put_one(out, s.step);
    put_one(out, uint32_t(s.reached));
    put(out, s.rng.s, 4);
    put_one(out, s.rng.spare);
    put_one(out, s.rng.has_spare);
    return out;
}

bool task_state_from_bytes(const uint8_t* data, size_t size, TaskState* s, std::string* error) {
    Reader r{data, size};
    char m[8];
    uint32_t ver = 0, nq = 0, nv = 0, na = 0, nw = 0, ng = 0, reached = 0;
    r.get(m, 8);
    r.get(&ver, 1);
    if (!r.ok || std::memcmp(m, magic, 8) != 0 || ver != version) {
        if (error) *error = "task state: not a task state (bad magic or version)";
        return false;
    }
    r.get(&nq, 1);
    r.get(&nv, 1);
    r.get(&na, 1);
    r.get(&nw, 1);
    r.get(&ng, 1);
    TaskState t;
    r.get_vector(&t.qpos, nq);
    r.get_vector(&t.qvel, nv);
    r.get_vector(&t.act, na);
    r.get_vector(&t.qacc_warmstart, nw);
    r.get_vector(&t.desired_goal, ng);
    r.get(&t.time, 1);
    r.get(&t.step, 1);
    r.get(&reached, 1);
    r.get(t.rng.s, 4);
    r.get(&t.rng.spare, 1);
    r.get(&t.rng.has_spare, 1);
    if (!r.ok || r.left != 0) {
        if (error) *error = "task state: truncated or trailing bytes";
        return false;
    }
    if (reached > 1 || !rng_state_valid(t.rng)) {
        if (error) *error = "task state: invalid reached flag or random stream state";
        return false;
    }
    t.reached = reached != 0;
    *s = std::move(t);
    return true;
}
