// Binary tensor files: the format of checkpoints and exported weights.
//
// A file is a list of named tensors. Layout (little-endian):
//   magic "HIDITNSR" (8 bytes), format version u32, entry count u32,
//   per entry: name length u32, name bytes, dtype u32, rank u32, dims u64[rank],
//              payload byte count u64, payload bytes,
//   CRC-32 (IEEE) u32 of every byte before it.
// Loading checks the magic, version, every length against the bytes that remain, dims against
// the payload size, unique names, and the checksum, so a truncated or corrupted file fails with a
// clear error (e.g. "weights.bin: truncated at byte 1234 (entry 'actor/l0/W' wants 4800 bytes,
// 120 remain)") and never allocates more than the file holds. Writing goes to PATH.tmp, flushes
// it to disk, then renames, so a kill never leaves a broken file at PATH.
//
//   TensorFileWriter w;
//   w.add_f32("actor/l0/W", W, {300, 32});
//   if (!w.write("weights.bin", &err)) ...
//   TensorFile f;
//   if (!f.load("weights.bin", &err) || !f.read_f32("actor/l0/W", W, {300, 32}, &err)) ...
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

enum class DType : uint32_t { f32 = 1, f64 = 2, i64 = 3, u8 = 4 };

struct TensorEntry {
    std::string name;
    DType dtype;
    std::vector<uint64_t> shape;
    std::vector<uint8_t> bytes;   // payload, little-endian values
};

class TensorFileWriter {
public:
    void add_f32(const std::string& name, const float* data, const std::vector<uint64_t>& shape);
    void add_f64(const std::string& name, const double* data, const std::vector<uint64_t>& shape);
    void add_i64(const std::string& name, const int64_t* data, const std::vector<uint64_t>& shape);
    void add_bytes(const std::string& name, const void* data, size_t size);   // shape {size}
    const std::vector<TensorEntry>& entries() const { return entries_; }
    // the whole file as bytes
    std::vector<uint8_t> serialize() const;
    // writes PATH.tmp, flushes it to disk, renames it to PATH; false with *error set on failure
    bool write(const std::string& path, std::string* error) const;

private:
    std::vector<TensorEntry> entries_;
};

class TensorFile {
public:
    bool load(const std::string& path, std::string* error);             // reads and parses
    bool parse(const uint8_t* data, size_t size, std::string* error);   // from memory
    const std::vector<TensorEntry>& entries() const { return entries_; }
    const TensorEntry* find(const std::string& name) const;             // null if absent
    // copy a tensor out, checking it exists with this dtype and exactly this shape
    bool read_f32(const std::string& name, float* dst, const std::vector<uint64_t>& shape,
                  std::string* error) const;
    bool read_f64(const std::string& name, double* dst, const std::vector<uint64_t>& shape,
                  std::string* error) const;
    bool read_i64(const std::string& name, int64_t* dst, const std::vector<uint64_t>& shape,
                  std::string* error) const;
    bool read_bytes(const std::string& name, void* dst, size_t size, std::string* error) const;

private:
    std::vector<TensorEntry> entries_;
    std::string source_;   // the path given to load, to prefix errors ("" after parse)
};

// false, with the first offending entry and element in *what, if an f32 or f64 entry holds a NaN
// or an infinity (a checkpoint of a diverged run is refused before it is written, and on load)
bool all_finite(const std::vector<TensorEntry>& entries, std::string* what);

// CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320) of size bytes, continuing from crc
uint32_t crc32_update(uint32_t crc, const uint8_t* data, size_t size);
