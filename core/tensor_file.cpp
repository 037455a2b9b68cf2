// Tensor files: serialisation, atomic write, strict parsing, typed reads.
#include "core/tensor_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace {

constexpr uint8_t kMagic[8] = {'H', 'I', 'D', 'I', 'T', 'N', 'S', 'R'};
constexpr uint32_t kVersion = 1;

size_t dtype_size(DType t) {
    switch (t) {
        case DType::f32: return 4;
        case DType::f64: return 8;
        case DType::i64: return 8;
        case DType::u8: return 1;
    }
    return 0;
}

const char* dtype_name(DType t) {
    switch (t) {
        case DType::f32: return "f32";
        case DType::f64: return "f64";
        case DType::i64: return "i64";
        case DType::u8: return "u8";
    }
    return "unknown";
}

std::string shape_text(const std::vector<uint64_t>& shape) {
    std::string s = "[";
    for (size_t i = 0; i < shape.size(); ++i) {
        if (i) s += ", ";
        s += std::to_string(shape[i]);
    }
    return s + "]";
}

// number of elements of a shape; false if the product overflows 64 bits
bool element_count(const std::vector<uint64_t>& shape, uint64_t* count) {
    uint64_t n = 1;
    for (uint64_t d : shape) {
        if (d != 0 && n > UINT64_MAX / d) return false;
        n *= d;
    }
    *count = n;
    return true;
}

// writes the low bytes of v little-endian at p and returns the position after them
uint8_t* put_le(uint8_t* p, uint64_t v, int bytes) {
    for (int b = 0; b < bytes; ++b) p[b] = uint8_t(v >> (8 * b));
    return p + bytes;
}

uint8_t* put_raw(uint8_t* p, const void* data, size_t size) {
    if (size) std::memcpy(p, data, size);
    return p + size;
}

uint64_t get_le(const uint8_t* p, int bytes) {
    uint64_t v = 0;
    for (int b = 0; b < bytes; ++b) v |= uint64_t(p[b]) << (8 * b);
    return v;
}

// values (count) to little-endian bytes through their bit patterns U (same size as T)
template <typename T, typename U>
std::vector<uint8_t> encode(const T* data, size_t count) {
    static_assert(sizeof(T) == sizeof(U), "bit pattern type must match the value type");
    std::vector<uint8_t> bytes(count * sizeof(T));
    for (size_t i = 0; i < count; ++i) {
        U u;
        std::memcpy(&u, data + i, sizeof u);
        for (size_t b = 0; b < sizeof(U); ++b) bytes[i * sizeof(U) + b] = uint8_t(u >> (8 * b));
    }
    return bytes;
}

template <typename T, typename U>
void decode(const std::vector<uint8_t>& bytes, T* dst) {
    const size_t count = bytes.size() / sizeof(T);
    for (size_t i = 0; i < count; ++i) {
        const U u = U(get_le(bytes.data() + i * sizeof(U), int(sizeof(U))));
        std::memcpy(dst + i, &u, sizeof u);
    }
}

TensorEntry make_entry(const std::string& name, DType dtype, const std::vector<uint64_t>& shape,
                       std::vector<uint8_t> bytes) {
    TensorEntry e;
    e.name = name;
    e.dtype = dtype;
    e.shape = shape;
    e.bytes = std::move(bytes);
    return e;
}

uint64_t shape_count(const std::vector<uint64_t>& shape) {
    uint64_t n = 0;
    return element_count(shape, &n) ? n : 0;
}

// bounds-checked little-endian reader over the file bytes; every failure names what it wanted
struct Cursor {
    const uint8_t* data;
    size_t size;
    size_t pos = 0;
    std::string* error;

    size_t remaining() const { return size - pos; }

    // false with a "truncated" error when fewer than bytes remain; what names the wanted field
    bool need(uint64_t bytes, const std::string& what) {
        if (bytes <= remaining()) return true;
        if (error) {
            *error = "truncated at byte " + std::to_string(pos) + " (" + what + " wants " +
                     std::to_string(bytes) + " bytes, " + std::to_string(remaining()) + " remain)";
        }
        return false;
    }
    bool u32(uint32_t* v, const std::string& what) {
        if (!need(4, what)) return false;
        *v = uint32_t(get_le(data + pos, 4));
        pos += 4;
        return true;
    }
    bool u64(uint64_t* v, const std::string& what) {
        if (!need(8, what)) return false;
        *v = get_le(data + pos, 8);
        pos += 8;
        return true;
    }
};

bool fail(std::string* error, const std::string& message) {
    if (error) *error = message;
    return false;
}

std::string errno_text() { return std::strerror(errno); }

// writes all size bytes to fd, retrying short writes and interruptions
bool write_all(int fd, const uint8_t* data, size_t size) {
    while (size > 0) {
        const ssize_t w = ::write(fd, data, size);
        if (w < 0) {
            if (errno == EINTR) continue;
            return false;
        }
        data += w;
        size -= size_t(w);
    }
    return true;
}

// flushes the directory holding path so the rename itself is durable (best effort)
void sync_parent_dir(const std::string& path) {
    const size_t slash = path.find_last_of('/');
    const std::string dir =
        slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
    const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) return;
    ::fsync(fd);
    ::close(fd);
}

struct CrcTable {
    uint32_t v[256];
};

constexpr CrcTable make_crc_table() {
    CrcTable t{};
    for (uint32_t i = 0; i < 256; ++i) {
        uint32_t c = i;
        for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
        t.v[i] = c;
    }
    return t;
}

constexpr CrcTable kCrcTable = make_crc_table();

// the index of the first non-finite value of n little-endian T values, or -1
template <class T>
int64_t first_non_finite(const uint8_t* bytes, size_t n) {
    for (size_t i = 0; i < n; ++i) {
        T v;
        std::memcpy(&v, bytes + i * sizeof(T), sizeof(T));
        if (!std::isfinite(v)) return int64_t(i);
    }
    return -1;
}

}  // namespace

uint32_t crc32_update(uint32_t crc, const uint8_t* data, size_t size) {
    uint32_t c = crc ^ 0xFFFFFFFFu;
    for (size_t i = 0; i < size; ++i) c = kCrcTable.v[(c ^ data[i]) & 0xFFu] ^ (c >> 8);
    return c ^ 0xFFFFFFFFu;
}

// ---- writer

void TensorFileWriter::add_f32(const std::string& name, const float* data,
                               const std::vector<uint64_t>& shape) {
    entries_.push_back(make_entry(name, DType::f32, shape,
                                  encode<float, uint32_t>(data, size_t(shape_count(shape)))));
}

void TensorFileWriter::add_f64(const std::string& name, const double* data,
                               const std::vector<uint64_t>& shape) {
    entries_.push_back(make_entry(name, DType::f64, shape,
                                  encode<double, uint64_t>(data, size_t(shape_count(shape)))));
}

void TensorFileWriter::add_i64(const std::string& name, const int64_t* data,
                               const std::vector<uint64_t>& shape) {
    entries_.push_back(make_entry(name, DType::i64, shape,
                                  encode<int64_t, uint64_t>(data, size_t(shape_count(shape)))));
}

void TensorFileWriter::add_bytes(const std::string& name, const void* data, size_t size) {
    const uint8_t* p = static_cast<const uint8_t*>(data);
    std::vector<uint8_t> bytes;
    if (size) bytes.assign(p, p + size);
    entries_.push_back(make_entry(name, DType::u8, {uint64_t(size)}, std::move(bytes)));
}

bool all_finite(const std::vector<TensorEntry>& entries, std::string* what) {
    for (const TensorEntry& e : entries) {
        int64_t bad = -1;
        if (e.dtype == DType::f32) bad = first_non_finite<float>(e.bytes.data(), e.bytes.size() / 4);
        if (e.dtype == DType::f64) bad = first_non_finite<double>(e.bytes.data(), e.bytes.size() / 8);
        if (bad >= 0) {
            if (what) *what = "'" + e.name + "' holds a non-finite value (element " + std::to_string(bad) + ")";
            return false;
        }
    }
    return true;
}

std::vector<uint8_t> TensorFileWriter::serialize() const {
    size_t total = 8 + 4 + 4 + 4;
    for (const TensorEntry& e : entries_)
        total += 4 + e.name.size() + 4 + 4 + 8 * e.shape.size() + 8 + e.bytes.size();
    std::vector<uint8_t> out(total);
    uint8_t* p = out.data();
    // header
    p = put_raw(p, kMagic, 8);
    p = put_le(p, kVersion, 4);
    p = put_le(p, entries_.size(), 4);
    // entries
    for (const TensorEntry& e : entries_) {
        p = put_le(p, e.name.size(), 4);
        p = put_raw(p, e.name.data(), e.name.size());
        p = put_le(p, uint32_t(e.dtype), 4);
        p = put_le(p, e.shape.size(), 4);
        for (uint64_t d : e.shape) p = put_le(p, d, 8);
        p = put_le(p, e.bytes.size(), 8);
        p = put_raw(p, e.bytes.data(), e.bytes.size());
    }
    // checksum of everything before it
    put_le(p, crc32_update(0, out.data(), total - 4), 4);
    return out;
}

bool TensorFileWriter::write(const std::string& path, std::string* error) const {
    // names must be unique, or the file would not load
    std::vector<std::string> names;
    names.reserve(entries_.size());
    for (const TensorEntry& e : entries_) names.push_back(e.name);
    std::sort(names.begin(), names.end());
    for (size_t i = 1; i < names.size(); ++i)
        if (names[i] == names[i - 1])
            return fail(error, path + ": duplicate tensor name '" + names[i] + "'");

    const std::vector<uint8_t> bytes = serialize();
    const std::string tmp = path + ".tmp";
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) return fail(error, tmp + ": cannot open for writing: " + errno_text());
    if (!write_all(fd, bytes.data(), bytes.size())) {
        const std::string why = errno_text();
        ::close(fd);
        ::unlink(tmp.c_str());
        return fail(error, tmp + ": write failed: " + why);
    }
    if (::fsync(fd) != 0) {
        const std::string why = errno_text();
        ::close(fd);
        ::unlink(tmp.c_str());
        return fail(error, tmp + ": fsync failed: " + why);
    }
    if (::close(fd) != 0) {
        const std::string why = errno_text();
        ::unlink(tmp.c_str());
        return fail(error, tmp + ": close failed: " + why);
    }
    if (::rename(tmp.c_str(), path.c_str()) != 0) {
        const std::string why = errno_text();
        ::unlink(tmp.c_str());
        return fail(error, path + ": cannot rename " + tmp + " to it: " + why);
    }
    sync_parent_dir(path);
    return true;
}

// ---- reader

bool TensorFile::load(const std::string& path, std::string* error) {
    entries_.clear();
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return fail(error, path + ": cannot open: " + errno_text());
    struct stat st;
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        ::close(fd);
        return fail(error, path + ": not a regular file");
    }
    // the buffer is the file's own size, read in full
    std::vector<uint8_t> bytes(size_t(st.st_size));
    size_t got = 0;
    while (got < bytes.size()) {
        const ssize_t r = ::read(fd, bytes.data() + got, bytes.size() - got);
        if (r < 0 && errno == EINTR) continue;
        if (r <= 0) {
            const std::string why = r < 0 ? errno_text() : "file shrank while reading";
            ::close(fd);
            return fail(error, path + ": read failed: " + why);
        }
        got += size_t(r);
    }
    ::close(fd);
    std::string why;
    const bool ok = parse(bytes.data(), bytes.size(), &why);
    source_ = path;
    return ok || fail(error, path + ": " + why);
}

bool TensorFile::parse(const uint8_t* data, size_t size, std::string* error) {
    entries_.clear();
    source_.clear();
    Cursor cur{data, size, 0, error};

    // header
    if (!cur.need(8, "header magic")) return false;
    if (std::memcmp(data, kMagic, 8) != 0) return fail(error, "not a tensor file (bad magic)");
    cur.pos = 8;
    uint32_t version = 0, count = 0;
    if (!cur.u32(&version, "header version")) return false;
    if (version != kVersion)
        return fail(error, "unsupported format version " + std::to_string(version) +
                               " (this build reads " + std::to_string(kVersion) + ")");
    if (!cur.u32(&count, "header entry count")) return false;

    // entries, each field checked against the bytes that remain before it is used
    std::vector<TensorEntry> entries;
    for (uint32_t i = 0; i < count; ++i) {
        const std::string index = "entry " + std::to_string(i);
        uint32_t name_len = 0;
        if (!cur.u32(&name_len, index + " name length")) return false;
        if (!cur.need(name_len, index + " name")) return false;
        TensorEntry e;
        e.name.assign(reinterpret_cast<const char*>(data + cur.pos), name_len);
        cur.pos += name_len;
        const std::string label = "entry '" + e.name + "'";
        uint32_t dtype = 0, rank = 0;
        if (!cur.u32(&dtype, label + " dtype")) return false;
        e.dtype = DType(dtype);
        if (dtype_size(e.dtype) == 0)
            return fail(error, label + " has unknown dtype " + std::to_string(dtype));
        if (!cur.u32(&rank, label + " rank")) return false;
        if (!cur.need(uint64_t(rank) * 8, label + " dims")) return false;
        e.shape.resize(rank);
        for (uint32_t r = 0; r < rank; ++r) cur.u64(&e.shape[r], label + " dims");
        uint64_t elements = 0;
        if (!element_count(e.shape, &elements) || elements > UINT64_MAX / dtype_size(e.dtype))
            return fail(error, label + " shape " + shape_text(e.shape) + " overflows");
        uint64_t payload = 0;
        if (!cur.u64(&payload, label + " payload size")) return false;
        const uint64_t expected = elements * dtype_size(e.dtype);
        if (payload != expected)
            return fail(error, label + " payload is " + std::to_string(payload) + " bytes but " +
                                   dtype_name(e.dtype) + " " + shape_text(e.shape) + " needs " +
                                   std::to_string(expected));
        if (!cur.need(payload, label)) return false;
        e.bytes.assign(data + cur.pos, data + cur.pos + payload);
        cur.pos += size_t(payload);
        for (const TensorEntry& prev : entries)
            if (prev.name == e.name) return fail(error, "duplicate tensor name '" + e.name + "'");
        entries.push_back(std::move(e));
    }

    // checksum, then nothing
    if (!cur.need(4, "checksum")) return false;
    if (cur.remaining() != 4)
        return fail(error, std::to_string(cur.remaining() - 4) +
                               " unexpected bytes after the last entry at byte " +
                               std::to_string(cur.pos));
    const uint32_t stored = uint32_t(get_le(data + cur.pos, 4));
    const uint32_t computed = crc32_update(0, data, cur.pos);
    if (stored != computed) {
        char buf[96];
        std::snprintf(buf, sizeof buf, "checksum mismatch (stored 0x%08x, computed 0x%08x)",
                      unsigned(stored), unsigned(computed));
        return fail(error, buf);
    }
    entries_ = std::move(entries);
    return true;
}

const TensorEntry* TensorFile::find(const std::string& name) const {
    for (const TensorEntry& e : entries_)
        if (e.name == name) return &e;
    return nullptr;
}

namespace {

// the entry called name, checked to have this dtype and exactly this shape; null with *error
const TensorEntry* checked_entry(const TensorFile& file, const std::string& source,
                                 const std::string& name, DType dtype,
                                 const std::vector<uint64_t>& shape, std::string* error) {
    const std::string where = source.empty() ? std::string() : source + ": ";
    const TensorEntry* e = file.find(name);
    if (!e) {
        fail(error, where + "tensor '" + name + "' not found");
        return nullptr;
    }
    if (e->dtype != dtype) {
        fail(error, where + "tensor '" + name + "' has dtype " + dtype_name(e->dtype) +
                        ", expected " + dtype_name(dtype));
        return nullptr;
    }
    if (e->shape != shape) {
        fail(error, where + "tensor '" + name + "' has shape " + shape_text(e->shape) +
                        ", expected " + shape_text(shape));
        return nullptr;
    }
    return e;
}

}  // namespace

bool TensorFile::read_f32(const std::string& name, float* dst, const std::vector<uint64_t>& shape,
                          std::string* error) const {
    const TensorEntry* e = checked_entry(*this, source_, name, DType::f32, shape, error);
    if (!e) return false;
    decode<float, uint32_t>(e->bytes, dst);
    return true;
}

bool TensorFile::read_f64(const std::string& name, double* dst, const std::vector<uint64_t>& shape,
                          std::string* error) const {
    const TensorEntry* e = checked_entry(*this, source_, name, DType::f64, shape, error);
    if (!e) return false;
    decode<double, uint64_t>(e->bytes, dst);
    return true;
}

bool TensorFile::read_i64(const std::string& name, int64_t* dst, const std::vector<uint64_t>& shape,
                          std::string* error) const {
    const TensorEntry* e = checked_entry(*this, source_, name, DType::i64, shape, error);
    if (!e) return false;
    decode<int64_t, uint64_t>(e->bytes, dst);
    return true;
}

bool TensorFile::read_bytes(const std::string& name, void* dst, size_t size,
                            std::string* error) const {
    const TensorEntry* e = checked_entry(*this, source_, name, DType::u8, {uint64_t(size)}, error);
    if (!e) return false;
    if (size) std::memcpy(dst, e->bytes.data(), size);
    return true;
}
