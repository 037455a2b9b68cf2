// Seeded mutations for the fuzz tests of the parsers of outside input: byte-level edits of any
// byte string (bit flips, byte changes, truncations, extensions, spans moved, words set to edge
// values), and entry-level edits of tensor files (entries dropped, duplicated, renamed,
// retyped, reshaped, resized, values set to edges) written back by a serializer of the format
// in core/tensor_file.h that is independent of TensorFileWriter, with a correct CRC, so the
// loaders behind the checksum see well-formed files with wrong contents.
//
//   Rng rng(1);
//   std::vector<uint8_t> bad = mutate_bytes(good, &rng);
//   fix_crc(&bad);                                  // CRC-valid, structure possibly broken
//   std::vector<TensorEntry> entries = parsed.entries();
//   mutate_entries(&entries, &rng);
//   std::vector<uint8_t> file = serialize_entries(entries);   // a valid tensor file
#pragma once
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "core/rng.h"
#include "core/tensor_file.h"

namespace fuzz {

inline void put_le(std::vector<uint8_t>* out, uint64_t v, int bytes) {
    for (int b = 0; b < bytes; ++b) out->push_back(uint8_t(v >> (8 * b)));
}

inline size_t dtype_bytes(DType t) {
    switch (t) {
        case DType::f32: return 4;
        case DType::f64: return 8;
        case DType::i64: return 8;
        case DType::u8: return 1;
    }
    return 1;
}

// rewrites the trailing CRC-32 over every byte before it (files shorter than 4 bytes unchanged)
inline void fix_crc(std::vector<uint8_t>* file) {
    if (file->size() < 4) return;
    const size_t n = file->size() - 4;
    const uint32_t crc = crc32_update(0, file->data(), n);
    for (int b = 0; b < 4; ++b) (*file)[n + size_t(b)] = uint8_t(crc >> (8 * b));
}

// the tensor file of entries, byte by byte from the layout in core/tensor_file.h; the payload
// size written is each entry's byte count, whatever its shape says
inline std::vector<uint8_t> serialize_entries(const std::vector<TensorEntry>& entries) {
    std::vector<uint8_t> out = {'H', 'I', 'D', 'I', 'T', 'N', 'S', 'R'};
    put_le(&out, 1, 4);
    put_le(&out, entries.size(), 4);
    for (const TensorEntry& e : entries) {
        put_le(&out, e.name.size(), 4);
        out.insert(out.end(), e.name.begin(), e.name.end());
        put_le(&out, uint32_t(e.dtype), 4);
        put_le(&out, e.shape.size(), 4);
        for (uint64_t d : e.shape) put_le(&out, d, 8);
        put_le(&out, e.bytes.size(), 8);
        out.insert(out.end(), e.bytes.begin(), e.bytes.end());
    }
    put_le(&out, 0, 4);
    fix_crc(&out);
    return out;
}

// an integer at the edges of what length and count fields hold
inline uint64_t edge_value(Rng* rng) {
    static const uint64_t edges[] = {0,
                                     1,
                                     2,
                                     7,
                                     0x7F,
                                     0xFF,
                                     0xFFFF,
                                     0x7FFFFFFF,
                                     0x80000000u,
                                     0xFFFFFFFFu,
                                     uint64_t(1) << 32,
                                     uint64_t(1) << 62,
                                     uint64_t(INT64_MAX),
                                     uint64_t(1) << 63,
                                     UINT64_MAX};
    const uint64_t pick = edges[rng->below(sizeof edges / sizeof edges[0])];
    // sometimes one off the edge
    switch (rng->below(4)) {
        case 0: return pick + 1;
        case 1: return pick - 1;
        default: return pick;
    }
}

// one random byte-level edit of bytes (which may be empty)
inline std::vector<uint8_t> mutate_bytes(const std::vector<uint8_t>& bytes, Rng* rng) {
    std::vector<uint8_t> out = bytes;
    const size_t n = out.size();
    switch (rng->below(n == 0 ? 1 : 8)) {
        case 0: {   // extension by random bytes
            const size_t extra = 1 + size_t(rng->below(64));
            for (size_t i = 0; i < extra; ++i) out.push_back(uint8_t(rng->next_u32()));
            break;
        }
        case 1: {   // one to four bit flips
            const int flips = 1 + int(rng->below(4));
            for (int f = 0; f < flips; ++f) out[size_t(rng->below(n))] ^= uint8_t(1u << rng->below(8));
            break;
        }
        case 2: {   // one to four bytes set to random values
            const int edits = 1 + int(rng->below(4));
            for (int e = 0; e < edits; ++e) out[size_t(rng->below(n))] = uint8_t(rng->next_u32());
            break;
        }
        case 3:   // truncation
            out.resize(size_t(rng->below(n)));
            break;
        case 4: {   // a 4- or 8-byte word at any offset set to an edge value
            const int width = rng->below(2) ? 8 : 4;
            if (n < size_t(width)) break;
            const size_t at = size_t(rng->below(n - size_t(width) + 1));
            const uint64_t v = edge_value(rng);
            for (int b = 0; b < width; ++b) out[at + size_t(b)] = uint8_t(v >> (8 * b));
            break;
        }
        case 5: {   // a span deleted
            const size_t at = size_t(rng->below(n));
            const size_t len = 1 + size_t(rng->below(n - at));
            out.erase(out.begin() + long(at), out.begin() + long(at + len));
            break;
        }
        case 6: {   // a span of the input inserted again elsewhere
            const size_t from = size_t(rng->below(n));
            const size_t len = 1 + size_t(rng->below(std::min<size_t>(n - from, 64)));
            const size_t at = size_t(rng->below(n + 1));
            const std::vector<uint8_t> span(bytes.begin() + long(from), bytes.begin() + long(from + len));
            out.insert(out.begin() + long(at), span.begin(), span.end());
            break;
        }
        default: {   // a NUL or 0xFF run
            const size_t at = size_t(rng->below(n));
            const size_t len = 1 + size_t(rng->below(std::min<size_t>(n - at, 16)));
            const uint8_t fill = rng->below(2) ? 0x00 : 0xFF;
            for (size_t i = 0; i < len; ++i) out[at + i] = fill;
            break;
        }
    }
    return out;
}

// payload bytes for count elements of dtype, random
inline std::vector<uint8_t> random_payload(uint64_t count, DType dtype, Rng* rng) {
    std::vector<uint8_t> bytes(size_t(count) * dtype_bytes(dtype));
    for (uint8_t& b : bytes) b = uint8_t(rng->next_u32());
    return bytes;
}

// one element of e set to a value at the edge of its type (integers, NaN, infinities, huge)
inline void set_edge_element(TensorEntry* e, Rng* rng) {
    const size_t width = dtype_bytes(e->dtype);
    if (e->bytes.size() < width) return;
    const size_t at = width * size_t(rng->below(e->bytes.size() / width));
    uint64_t bits = 0;
    if (e->dtype == DType::f32) {
        static const float values[] = {std::numeric_limits<float>::quiet_NaN(),
                                       std::numeric_limits<float>::infinity(),
                                       -std::numeric_limits<float>::infinity(),
                                       std::numeric_limits<float>::max(), 1e-45f, -0.0f, 0.0f};
        uint32_t u;
        std::memcpy(&u, &values[rng->below(7)], 4);
        bits = u;
    } else if (e->dtype == DType::f64) {
        static const double values[] = {std::numeric_limits<double>::quiet_NaN(),
                                        std::numeric_limits<double>::infinity(),
                                        -std::numeric_limits<double>::infinity(),
                                        std::numeric_limits<double>::max(), 1e300, -1e300, 0.0};
        std::memcpy(&bits, &values[rng->below(7)], 8);
    } else if (e->dtype == DType::i64) {
        bits = edge_value(rng);
        if (rng->below(2)) bits = ~bits + 1;   // the negative, wrapping
    } else {
        bits = rng->next_u32();
    }
    for (size_t b = 0; b < width; ++b) e->bytes[at + b] = uint8_t(bits >> (8 * b));
}

// one random entry-level edit; the entries stay writable by serialize_entries and, unless
// names collide, parseable
inline void mutate_entries(std::vector<TensorEntry>* entries, Rng* rng) {
    if (entries->empty()) return;
    TensorEntry& e = (*entries)[size_t(rng->below(entries->size()))];
    uint64_t count = 1;
    for (uint64_t d : e.shape) count *= d;
    switch (rng->below(10)) {
        case 0:   // entry dropped
            entries->erase(entries->begin() + long(&e - entries->data()));
            break;
        case 1:   // entry duplicated (same name)
            entries->push_back(e);
            break;
        case 2: {   // renamed: one character changed, emptied, or swapped with another's name
            const uint64_t how = rng->below(3);
            if (how == 0 && !e.name.empty()) e.name[size_t(rng->below(e.name.size()))] ^= 1;
            else if (how == 1) e.name.clear();
            else std::swap(e.name, (*entries)[size_t(rng->below(entries->size()))].name);
            break;
        }
        case 3: {   // retyped, the payload reinterpreted as the new dtype's elements
            static const DType types[] = {DType::f32, DType::f64, DType::i64, DType::u8};
            e.dtype = types[rng->below(4)];
            const size_t width = dtype_bytes(e.dtype);
            e.bytes.resize(e.bytes.size() / width * width);
            e.shape = {uint64_t(e.bytes.size() / width)};
            break;
        }
        case 4:   // reshaped, same element count: flattened, or a unit dim added or removed
            if (rng->below(2)) e.shape = {count};
            else if (rng->below(2) || e.shape.empty()) e.shape.insert(e.shape.begin() + long(rng->below(e.shape.size() + 1)), 1);
            else e.shape.erase(e.shape.begin() + long(rng->below(e.shape.size())));
            break;
        case 5: {   // resized: one dim one larger or smaller (or zero), random payload
            if (e.shape.empty()) e.shape = {1};
            uint64_t& d = e.shape[size_t(rng->below(e.shape.size()))];
            const uint64_t how = rng->below(3);
            d = how == 0 ? d + 1 : how == 1 && d > 0 ? d - 1 : 0;
            uint64_t n = 1;
            for (uint64_t s : e.shape) n *= s;
            e.bytes = random_payload(n, e.dtype, rng);
            break;
        }
        case 6:   // payload and shape emptied
            e.shape = {0};
            e.bytes.clear();
            break;
        case 7:   // text replaced (for byte entries such as activation names)
            if (e.dtype == DType::u8) {
                static const char* const texts[] = {"", "relu", "tanh", "mish", "none", "r\0lu",
                                                    "RELU", "relu "};
                const uint64_t t = rng->below(8);
                const size_t len = t == 5 ? 4 : std::strlen(texts[t]);
                e.bytes.assign(texts[t], texts[t] + len);
                e.shape = {uint64_t(len)};
                break;
            }
            set_edge_element(&e, rng);
            break;
        default:   // one to three elements set to edge values
            for (uint64_t k = 1 + rng->below(3); k > 0; --k) set_edge_element(&e, rng);
            break;
    }
}

}  // namespace fuzz
