#include "env/text_format.h"

#include <cstdarg>
#include <cstdio>
#include <cstdlib>

std::string num(double v) {
    // the fewest significant digits that round-trip
    char buf[32];
    for (int digits = 6; digits <= 17; ++digits) {
        std::snprintf(buf, sizeof buf, "%.*g", digits, v);
        if (std::strtod(buf, nullptr) == v) break;
    }
    return buf;
}

std::string vec3(double x, double y, double z) { return num(x) + " " + num(y) + " " + num(z); }

void append_format(std::string& out, const char* format, ...) {
    va_list args;
    va_start(args, format);
    va_list copy;
    va_copy(copy, args);
    const int n = std::vsnprintf(nullptr, 0, format, copy);
    va_end(copy);
    if (n > 0) {
        const size_t old = out.size();
        out.resize(old + size_t(n) + 1);
        std::vsnprintf(&out[old], size_t(n) + 1, format, args);
        out.resize(old + size_t(n));
    }
    va_end(args);
}
