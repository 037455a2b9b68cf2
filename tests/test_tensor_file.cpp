// Tensor files: bit-exact round trip of every dtype (including empty, rank-0 and rank-3 shapes),
// the byte layout against values written by hand, every truncation and every single-byte
// corruption of a small file rejected, typed reads naming the tensor, errors naming the path,
// no PATH.tmp left behind, and the finite-value scan of checkpoints.
#include "core/tensor_file.h"
#include "tests/check.h"

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace {

bool contains(const std::string& s, const std::string& part) {
    return s.find(part) != std::string::npos;
}

bool exists(const std::string& path) { return ::access(path.c_str(), F_OK) == 0; }

// a small file of two entries: f32 (2 x 1) "ab" and u8 "c"
std::vector<uint8_t> small_file() {
    TensorFileWriter w;
    const float ab[2] = {1.5f, -2.0f};
    w.add_f32("ab", ab, {2, 1});
    w.add_bytes("c", "xyz", 3);
    return w.serialize();
}

}  // namespace

int main() {
    char dir_template[] = "/tmp/test_tensor_file_XXXXXX";
    const char* dir = ::mkdtemp(dir_template);
    CHECK(dir != nullptr);
    const std::string path = std::string(dir) + "/weights.bin";

    // CRC-32 check value of "123456789"
    CHECK(crc32_update(0, reinterpret_cast<const uint8_t*>("123456789"), 9) == 0xCBF43926u);
    // continuing a CRC over a split buffer equals one pass
    CHECK(crc32_update(crc32_update(0, reinterpret_cast<const uint8_t*>("1234"), 4),
                       reinterpret_cast<const uint8_t*>("56789"), 5) == 0xCBF43926u);

    // round trip of every dtype and shape kind
    const float f32[12] = {0.0f, -0.0f, 1.0f, -1.5f, 3.14159f, 1e-40f /* subnormal */,
                           std::numeric_limits<float>::infinity(),
                           std::numeric_limits<float>::quiet_NaN(),
                           std::numeric_limits<float>::max(), std::numeric_limits<float>::min(),
                           -7.25f, 65504.0f};
    double f64[12];
    for (int i = 0; i < 12; ++i) f64[i] = std::ldexp(double(i) - 5.3, 3 * i - 20);
    f64[0] = -0.0;
    f64[1] = std::numeric_limits<double>::denorm_min();
    const int64_t i64[4] = {0, -1, std::numeric_limits<int64_t>::min(),
                            std::numeric_limits<int64_t>::max()};
    const double scalar = -2.5;
    {
        TensorFileWriter w;
        w.add_f32("net/W", f32, {3, 4});
        w.add_f64("cube", f64, {2, 3, 2});
        w.add_i64("steps", i64, {4});
        w.add_bytes("note", "hello", 5);
        w.add_f32("empty", nullptr, {0});
        w.add_f64("empty3", nullptr, {2, 0, 3});
        w.add_bytes("nothing", nullptr, 0);
        w.add_f64("scalar", &scalar, {});
        std::string err;
        CHECK(w.write(path, &err));
        CHECK(exists(path));
        CHECK(!exists(path + ".tmp"));
        // an existing file is replaced in the same way
        CHECK(w.write(path, &err));
        CHECK(!exists(path + ".tmp"));
    }
    {
        TensorFile f;
        std::string err;
        CHECK(f.load(path, &err));
        CHECK(f.entries().size() == 8);
        float g32[12];
        double g64[12], gs = 0.0;
        int64_t gi[4];
        char note[5];
        CHECK(f.read_f32("net/W", g32, {3, 4}, &err));
        CHECK(std::memcmp(g32, f32, sizeof f32) == 0);   // bits, NaN and -0 included
        CHECK(f.read_f64("cube", g64, {2, 3, 2}, &err));
        CHECK(std::memcmp(g64, f64, sizeof f64) == 0);
        CHECK(f.read_i64("steps", gi, {4}, &err));
        CHECK(std::memcmp(gi, i64, sizeof i64) == 0);
        CHECK(f.read_bytes("note", note, 5, &err));
        CHECK(std::memcmp(note, "hello", 5) == 0);
        CHECK(f.read_f32("empty", nullptr, {0}, &err));
        CHECK(f.read_f64("empty3", nullptr, {2, 0, 3}, &err));
        CHECK(f.read_bytes("nothing", nullptr, 0, &err));
        CHECK(f.read_f64("scalar", &gs, {}, &err));
        CHECK(gs == scalar);
        const TensorEntry* e = f.find("cube");
        CHECK(e && e->dtype == DType::f64 && e->shape == std::vector<uint64_t>({2, 3, 2}));
        CHECK(e->bytes.size() == 12 * 8);
        CHECK(f.find("absent") == nullptr);

        // wrong dtype, wrong shape, missing name: each names the tensor and the file
        CHECK(!f.read_f64("net/W", g64, {3, 4}, &err));
        CHECK(contains(err, "'net/W'") && contains(err, "dtype f32") && contains(err, path));
        CHECK(!f.read_f32("net/W", g32, {4, 3}, &err));
        CHECK(contains(err, "'net/W'") && contains(err, "[3, 4]") && contains(err, "[4, 3]"));
        CHECK(!f.read_f64("scalar", g64, {1}, &err));
        CHECK(contains(err, "'scalar'") && contains(err, "shape []"));
        CHECK(!f.read_i64("stepz", gi, {4}, &err));
        CHECK(contains(err, "'stepz'") && contains(err, "not found"));
        CHECK(!f.read_bytes("note", note, 4, &err));
        CHECK(contains(err, "'note'"));
    }

    // the byte layout, read back by hand
    {
        const std::vector<uint8_t> b = small_file();
        // magic, version 1, 2 entries
        CHECK(std::memcmp(b.data(), "HIDITNSR", 8) == 0);
        CHECK(b[8] == 1 && b[9] == 0 && b[10] == 0 && b[11] == 0);
        CHECK(b[12] == 2 && b[13] == 0);
        // entry 0: name length 2, "ab", dtype 1 (f32), rank 2, dims 2 and 1, 8 payload bytes
        size_t p = 16;
        CHECK(b[p] == 2 && b[p + 4] == 'a' && b[p + 5] == 'b');
        p += 6;
        CHECK(b[p] == 1 && b[p + 4] == 2);
        p += 8;
        CHECK(b[p] == 2 && b[p + 8] == 1);
        p += 16;
        CHECK(b[p] == 8);
        p += 8;
        // 1.5f = 0x3FC00000, little-endian
        CHECK(b[p] == 0x00 && b[p + 1] == 0x00 && b[p + 2] == 0xC0 && b[p + 3] == 0x3F);
        // the last 4 bytes are the CRC of the rest
        const size_t n = b.size();
        const uint32_t crc = uint32_t(b[n - 4]) | uint32_t(b[n - 3]) << 8 |
                             uint32_t(b[n - 2]) << 16 | uint32_t(b[n - 1]) << 24;
        CHECK(crc == crc32_update(0, b.data(), n - 4));
        TensorFile f;
        std::string err;
        CHECK(f.parse(b.data(), n, &err));
    }

    // every truncation fails cleanly; the one inside the payload says what it wanted
    {
        const std::vector<uint8_t> b = small_file();
        for (size_t len = 0; len < b.size(); ++len) {
            // a copy of exactly len bytes, so reading past it would be caught by tools
            std::vector<uint8_t> cut(b.begin(), b.begin() + len);
            TensorFile f;
            std::string err;
            CHECK(!f.parse(cut.data(), cut.size(), &err));
            CHECK(!err.empty());
            CHECK(f.entries().empty());
        }
        TensorFile f;
        std::string err;
        CHECK(!f.parse(b.data(), 16 + 6 + 8 + 16 + 8 + 3, &err));
        CHECK(err == "truncated at byte 54 (entry 'ab' wants 8 bytes, 3 remain)");
    }

    // every single-byte corruption is detected
    {
        const std::vector<uint8_t> b = small_file();
        for (size_t i = 0; i < b.size(); ++i)
            for (uint8_t flip : {uint8_t(0x01), uint8_t(0x80), uint8_t(0xFF), uint8_t(0x10)}) {
                std::vector<uint8_t> bad = b;
                bad[i] ^= flip;
                TensorFile f;
                std::string err;
                CHECK(!f.parse(bad.data(), bad.size(), &err));
                CHECK(!err.empty());
            }
        // a payload flip passes the structure checks and is caught by the checksum
        std::vector<uint8_t> bad = b;
        bad[54] ^= 0x01;
        TensorFile f;
        std::string err;
        CHECK(!f.parse(bad.data(), bad.size(), &err));
        CHECK(contains(err, "checksum mismatch"));
        // a trailing byte is rejected too
        bad = b;
        bad.push_back(0);
        CHECK(!f.parse(bad.data(), bad.size(), &err));
        CHECK(contains(err, "unexpected bytes"));
    }

    // a huge declared payload is rejected before anything is allocated for it
    {
        std::vector<uint8_t> b = small_file();
        // rank 2 dims of entry 0 -> 2^40 x 1 and payload 2^42 bytes: consistent, but not there
        b[30 + 5] = 1;    // dim 0 = 2 + 2^40
        b[46 + 5] = 4;    // payload = 8 + 2^42 = (2 + 2^40) * 4
        TensorFile f;
        std::string err;
        CHECK(!f.parse(b.data(), b.size(), &err));
        CHECK(contains(err, "truncated") && contains(err, "entry 'ab'"));
    }

    // a missing file names the path; duplicates and unwritable places fail without a file
    {
        TensorFile f;
        std::string err;
        const std::string missing = std::string(dir) + "/no_such.bin";
        CHECK(!f.load(missing, &err));
        CHECK(contains(err, missing));
        TensorFileWriter w;
        const double one = 1.0;
        w.add_f64("x", &one, {1});
        w.add_f64("x", &one, {1});
        const std::string dup = std::string(dir) + "/dup.bin";
        CHECK(!w.write(dup, &err));
        CHECK(contains(err, "duplicate") && contains(err, "'x'"));
        CHECK(!exists(dup) && !exists(dup + ".tmp"));
        TensorFileWriter ok;
        ok.add_f64("x", &one, {1});
        const std::string nowhere = std::string(dir) + "/no_dir/w.bin";
        CHECK(!ok.write(nowhere, &err));
        CHECK(contains(err, nowhere + ".tmp"));
        // a corrupted file on disk names its path
        std::vector<uint8_t> b = ok.serialize();
        b[b.size() - 1] ^= 0x55;
        const std::string corrupt = std::string(dir) + "/corrupt.bin";
        FILE* fp = std::fopen(corrupt.c_str(), "wb");
        CHECK(fp && std::fwrite(b.data(), 1, b.size(), fp) == b.size());
        std::fclose(fp);
        CHECK(!f.load(corrupt, &err));
        CHECK(contains(err, corrupt) && contains(err, "checksum mismatch"));
        ::unlink(corrupt.c_str());
    }

    // all_finite names the first f32 / f64 entry holding a NaN or an infinity, and its element;
    // integer and byte entries are not values to scan
    {
        std::string what, err;
        TensorFileWriter w;
        const float fine[3] = {1.0f, -0.0f, std::numeric_limits<float>::max()};
        const int64_t ints[1] = {-1};
        w.add_f32("fine", fine, {3});
        w.add_i64("ints", ints, {1});
        w.add_bytes("raw", "\xff\xff\xff\x7f", 4);
        CHECK(all_finite(w.entries(), &what) && what.empty());
        const double d[4] = {0.0, 1e300, -std::numeric_limits<double>::infinity(), 2.0};
        w.add_f64("d", d, {2, 2});
        const float nan[2] = {0.0f, std::numeric_limits<float>::quiet_NaN()};
        w.add_f32("later", nan, {2});
        CHECK(!all_finite(w.entries(), &what));
        CHECK(what == "'d' holds a non-finite value (element 2)");
        TensorFile f;
        const std::vector<uint8_t> bytes = w.serialize();
        CHECK(f.parse(bytes.data(), bytes.size(), &err));
        CHECK(!all_finite(f.entries(), &what) && contains(what, "'d'"));
        TensorFileWriter only_nan;
        only_nan.add_f32("later", nan, {2});
        CHECK(!all_finite(only_nan.entries(), &what) && what == "'later' holds a non-finite value (element 1)");
    }

    ::unlink(path.c_str());
    ::rmdir(dir);
    std::printf("tensor_file ok\n");
    return 0;
}
