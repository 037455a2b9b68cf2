// Counts heap allocations in a test binary by replacing the global operator new. Include it in
// exactly one source file of the binary (each test is one file), then compare
// allocation_count() before and after the code that must not allocate.
#pragma once
#include <cstdlib>
#include <new>

// gcc 12 inlines the counting operator new / delete into std::vector and then reports them as a
// mismatched pair (a false positive), in the rest of the including file
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace alloc_counter_detail {
inline long count = 0;
}

inline long allocation_count() { return alloc_counter_detail::count; }

void* operator new(std::size_t size) {
    ++alloc_counter_detail::count;
    if (void* p = std::malloc(size ? size : 1)) return p;
    throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
