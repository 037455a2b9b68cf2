// Fuzzing of the tensor file parser (core/tensor_file.h), seeded and bounded: thousands of
// mutated valid files (bit flips, byte changes, truncations, extensions, spans moved, words set
// to edge values), with and without the CRC recomputed, every truncation, every length field set
// to edge values, huge dims, zero-length and duplicate names. Each must load or fail with a
// message; a file that loads must be exactly what an independent serializer writes for the
// entries it gave; no single allocation may exceed a small multiple of the file size.
#include "core/rng.h"
#include "core/tensor_file.h"
#include "tests/check.h"
#include "tests/fuzz_mutate.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <new>
#include <string>
#include <vector>

// the largest single allocation requested since the last reset
namespace {
size_t largest_request = 0;
}

void* operator new(std::size_t size) {
    if (size > largest_request) largest_request = size;
    if (void* p = std::malloc(size ? size : 1)) return p;
    throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace {

bool contains(const std::string& s, const std::string& part) {
    return s.find(part) != std::string::npos;
}

// entries of every dtype and shape kind
std::vector<uint8_t> mixed_file() {
    TensorFileWriter w;
    const float W[6] = {1.0f, -2.0f, 0.5f, 3.0f, -0.25f, 8.0f};
    const double cube[8] = {1, 2, 3, 4, 5, 6, 7, 8};
    const int64_t sizes[3] = {3, 2, 1};
    const double scalar = -1.5;
    w.add_f32("net/layer0/W", W, {2, 3});
    w.add_f64("cube", cube, {2, 2, 2});
    w.add_i64("net/sizes", sizes, {3});
    w.add_bytes("net/hidden_activation", "relu", 4);
    w.add_f32("empty", nullptr, {0});
    w.add_f64("scalar", &scalar, {});
    return w.serialize();
}

// one entry with an empty name, one with a name of NUL and 0xFF bytes
std::vector<uint8_t> odd_names_file() {
    TensorFileWriter w;
    const int64_t v[2] = {-1, 1};
    w.add_i64("", v, {2});
    w.add_bytes(std::string("\0\xff", 2), "ab", 2);
    return w.serialize();
}

std::vector<uint8_t> no_entries_file() { return TensorFileWriter().serialize(); }

// the offsets and widths of every length, count and type field of a valid file
struct Field {
    size_t offset;
    int width;
};

std::vector<Field> length_fields(const std::vector<uint8_t>& file) {
    const auto get = [&](size_t at, int width) {
        uint64_t v = 0;
        for (int b = 0; b < width; ++b) v |= uint64_t(file[at + size_t(b)]) << (8 * b);
        return v;
    };
    std::vector<Field> fields = {{8, 4}, {12, 4}};   // version, entry count
    size_t pos = 16;
    for (uint64_t e = get(12, 4); e > 0; --e) {
        fields.push_back({pos, 4});   // name length
        pos += 4 + get(pos, 4);
        fields.push_back({pos, 4});   // dtype
        fields.push_back({pos + 4, 4});   // rank
        const uint64_t rank = get(pos + 4, 4);
        pos += 8;
        for (uint64_t r = 0; r < rank; ++r, pos += 8) fields.push_back({pos, 8});   // dims
        fields.push_back({pos, 8});   // payload size
        pos += 8 + get(pos, 8);
    }
    CHECK(pos + 4 == file.size());
    return fields;
}

struct Outcome {
    int loaded = 0;
    int failed = 0;
};

// parses bytes and checks what any outcome must satisfy; returns whether it loaded
bool parse_checked(const std::vector<uint8_t>& bytes, Outcome* outcome, std::string* message) {
    TensorFile f;
    std::string error;
    largest_request = 0;
    const bool ok = f.parse(bytes.data(), bytes.size(), &error);
    const size_t request = largest_request;
    if (request > 16 * bytes.size() + 4096) {
        std::fprintf(stderr, "parse of %zu bytes allocated %zu bytes at once\n", bytes.size(), request);
        CHECK(false);
    }
    if (ok) {
        // a strict parser accepts exactly what the serializer writes for what it returned
        CHECK(fuzz::serialize_entries(f.entries()) == bytes);
        ++outcome->loaded;
    } else {
        CHECK(!error.empty());
        CHECK(f.entries().empty());
        ++outcome->failed;
    }
    if (message) *message = error;
    return ok;
}

}  // namespace

int main() {
    const std::vector<std::vector<uint8_t>> bases = {mixed_file(), odd_names_file(), no_entries_file()};
    Outcome total;

    // the bases themselves load, names and all
    for (const std::vector<uint8_t>& b : bases) CHECK(parse_checked(b, &total, nullptr));
    {
        TensorFile f;
        std::string error;
        CHECK(f.parse(bases[1].data(), bases[1].size(), &error));
        CHECK(f.find("") != nullptr && f.find("")->shape == std::vector<uint64_t>{2});
    }

    // random byte-level mutations, one to three edits, half with the CRC recomputed
    Rng rng(20240801);
    Outcome mutated, mutated_crc;
    for (int i = 0; i < 20000; ++i) {
        std::vector<uint8_t> bytes = bases[size_t(rng.below(bases.size()))];
        for (uint64_t k = 1 + rng.below(3); k > 0; --k) bytes = fuzz::mutate_bytes(bytes, &rng);
        const bool with_crc = i % 2 == 1;
        if (with_crc) fuzz::fix_crc(&bytes);
        parse_checked(bytes, with_crc ? &mutated_crc : &mutated, nullptr);
    }
    // without the CRC fixed, only edits that leave the bytes as they were can load
    CHECK(mutated.failed > 9800);
    CHECK(mutated_crc.failed > 0);

    // every truncation fails and says so
    const std::vector<uint8_t>& mixed = bases[0];
    for (size_t n = 0; n < mixed.size(); ++n) {
        std::vector<uint8_t> cut(mixed.begin(), mixed.begin() + long(n));
        std::string error;
        CHECK(!parse_checked(cut, &total, &error));
        CHECK(contains(error, "truncated") || contains(error, "bad magic") ||
              contains(error, "unexpected bytes") || contains(error, "checksum"));
    }
    // every extension fails (CRC fixed or not)
    for (size_t extra = 1; extra <= 40; ++extra) {
        std::vector<uint8_t> longer = mixed;
        longer.insert(longer.end() - 4, extra, uint8_t(extra));
        CHECK(!parse_checked(longer, &total, nullptr));
        fuzz::fix_crc(&longer);
        std::string error;
        CHECK(!parse_checked(longer, &total, &error));
        CHECK(contains(error, "unexpected bytes"));
    }

    // every length, count and type field set to every edge value, CRC recomputed
    int field_cases = 0;
    for (const std::vector<uint8_t>& base : bases) {
        for (const Field& field : length_fields(base)) {
            for (uint64_t e = 0; e < 60; ++e) {
                Rng edge(e);
                const uint64_t v = fuzz::edge_value(&edge);
                std::vector<uint8_t> bytes = base;
                for (int b = 0; b < field.width; ++b) bytes[field.offset + size_t(b)] = uint8_t(v >> (8 * b));
                fuzz::fix_crc(&bytes);
                std::string error;
                const bool ok = parse_checked(bytes, &total, &error);
                // a changed version or entry count never loads (other fields may, e.g. f64 -> i64)
                if (field.offset == 8 || field.offset == 12) CHECK(!ok || bytes == base);
                ++field_cases;
            }
        }
    }

    // huge dims: the element count overflows, disagrees with the payload, or the payload is
    // larger than the file; none allocates for the claimed size
    {
        struct Huge {
            std::vector<uint64_t> shape;
            uint64_t claimed_payload;   // the payload size field
            const char* message;
        };
        const Huge cases[] = {
            {{uint64_t(1) << 40, uint64_t(1) << 40}, 16, "overflows"},
            {{uint64_t(1) << 31, uint64_t(1) << 31}, 16, "overflows"},
            {{UINT64_MAX}, 16, "overflows"},
            {{uint64_t(1) << 30, uint64_t(1) << 30}, 16, "payload is"},
            {{uint64_t(1) << 60}, uint64_t(1) << 62, "truncated"},
            {{uint64_t(1) << 20, 0, uint64_t(1) << 50}, 4, "payload is"},
        };
        for (const Huge& h : cases) {
            TensorEntry e;
            e.name = "huge";
            e.dtype = DType::f32;
            e.shape = h.shape;
            e.bytes.assign(16, 0x41);
            std::vector<uint8_t> bytes = fuzz::serialize_entries({e});
            // the payload size field sits 8 bytes before the payload
            const size_t at = bytes.size() - 4 - 16 - 8;
            for (int b = 0; b < 8; ++b) bytes[at + size_t(b)] = uint8_t(h.claimed_payload >> (8 * b));
            fuzz::fix_crc(&bytes);
            std::string error;
            CHECK(!parse_checked(bytes, &total, &error));
            CHECK(contains(error, h.message));
        }
        // a rank far beyond the bytes left
        TensorEntry e;
        e.name = "rank";
        e.dtype = DType::u8;
        e.shape = {0};
        std::vector<uint8_t> bytes = fuzz::serialize_entries({e});
        const size_t rank_at = 16 + 4 + 4 + 4;
        for (int b = 0; b < 4; ++b) bytes[rank_at + size_t(b)] = 0xFF;
        fuzz::fix_crc(&bytes);
        std::string error;
        CHECK(!parse_checked(bytes, &total, &error));
        CHECK(contains(error, "dims"));
    }

    // duplicate names (the writer's own check bypassed) fail, naming the tensor
    {
        TensorFile f;
        std::string error;
        CHECK(f.parse(mixed.data(), mixed.size(), &error));
        std::vector<TensorEntry> entries = f.entries();
        entries.push_back(entries[2]);
        const std::vector<uint8_t> bytes = fuzz::serialize_entries(entries);
        CHECK(!parse_checked(bytes, &total, &error));
        CHECK(contains(error, "duplicate tensor name 'net/sizes'"));
    }

    // through load: errors name the path; an empty file and a directory fail cleanly
    {
        char dir_template[] = "/tmp/test_fuzz_tensor_file_XXXXXX";
        const char* dir = ::mkdtemp(dir_template);
        CHECK(dir != nullptr);
        const std::string path = std::string(dir) + "/f.bin";
        for (int i = 0; i < 50; ++i) {
            const std::vector<uint8_t> bytes = fuzz::mutate_bytes(mixed, &rng);
            FILE* out = std::fopen(path.c_str(), "wb");
            CHECK(out != nullptr);
            CHECK(std::fwrite(bytes.data(), 1, bytes.size(), out) == bytes.size() || bytes.empty());
            CHECK(std::fclose(out) == 0);
            TensorFile f;
            std::string error;
            if (!f.load(path, &error)) CHECK(error.compare(0, path.size(), path) == 0);
        }
        TensorFile f;
        std::string error;
        CHECK(!f.load(dir, &error) && contains(error, "not a regular file"));
        CHECK(!f.load(std::string(dir) + "/absent", &error) && contains(error, "cannot open"));
        CHECK(std::remove(path.c_str()) == 0);
        CHECK(::rmdir(dir) == 0);
    }

    std::printf("tensor file fuzz: %d byte-mutated (%d loaded), %d byte-mutated with CRC fixed "
                "(%d loaded), %d length-field edits, %d other cases\n",
                mutated.loaded + mutated.failed, mutated.loaded,
                mutated_crc.loaded + mutated_crc.failed, mutated_crc.loaded, field_cases,
                total.loaded + total.failed - field_cases);
    return 0;
}
