// CacheAlignedFloats: a std::vector<float> whose storage starts on a 64-byte boundary (a cache
// line), so arrays placed in it at multiples of kFloatsPerLine floats start on lines too: the
// gemm kernels' vector loads of their rows then never straddle two lines.
//
//   CacheAlignedFloats buffer(round_up_to_line(rows) * cols, 0.0f);
#pragma once
#include <cstddef>
#include <new>
#include <vector>

constexpr size_t kCacheLineBytes = 64;
constexpr size_t kFloatsPerLine = kCacheLineBytes / sizeof(float);

template <class T>
struct CacheLineAllocator {
    using value_type = T;
    CacheLineAllocator() = default;
    template <class U>
    CacheLineAllocator(const CacheLineAllocator<U>&) {}
    T* allocate(size_t n) {
        return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t(kCacheLineBytes)));
    }
    void deallocate(T* p, size_t) { ::operator delete(p, std::align_val_t(kCacheLineBytes)); }
    template <class U>
    bool operator==(const CacheLineAllocator<U>&) const { return true; }
    template <class U>
    bool operator!=(const CacheLineAllocator<U>&) const { return false; }
};

using CacheAlignedFloats = std::vector<float, CacheLineAllocator<float>>;

// n rounded up to a whole number of cache lines of floats
inline size_t round_up_to_line(size_t n) {
    return (n + kFloatsPerLine - 1) / kFloatsPerLine * kFloatsPerLine;
}

// a row stride (in floats) of at least n for row-by-row arrays: whole cache lines, and an odd
// number of them, so that the rows of a column panel spread over every cache set instead of
// piling into the few that a power-of-two stride maps to
inline int spread_row_stride(int n) {
    size_t lines = round_up_to_line(size_t(n > 0 ? n : 1)) / kFloatsPerLine;
    if (lines % 2 == 0) ++lines;
    return int(lines * kFloatsPerLine);
}
