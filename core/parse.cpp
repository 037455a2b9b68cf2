#include "core/parse.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

bool parse_double(const std::string& text, double* out) {
    if (text.empty() || std::isspace(static_cast<unsigned char>(text[0]))) return false;
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(text.c_str(), &end);
    if (*end != '\0' || errno == ERANGE || !std::isfinite(v)) return false;
    *out = v;
    return true;
}

bool parse_int64(const std::string& text, int64_t* out) {
    if (text.empty() || std::isspace(static_cast<unsigned char>(text[0]))) return false;
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(text.c_str(), &end, 10);
    if (*end != '\0' || errno == ERANGE) return false;
    *out = int64_t(v);
    return true;
}

bool parse_uint64(const std::string& text, uint64_t* out) {
    if (text.empty() || !std::isdigit(static_cast<unsigned char>(text[0]))) return false;
    char* end = nullptr;
    errno = 0;
    const unsigned long long v = std::strtoull(text.c_str(), &end, 10);
    if (*end != '\0' || errno == ERANGE) return false;
    *out = uint64_t(v);
    return true;
}

bool parse_bool(const std::string& text, bool* out) {
    if (text == "1" || text == "true" || text == "on" || text == "yes") {
        *out = true;
        return true;
    }
    if (text == "0" || text == "false" || text == "off" || text == "no") {
        *out = false;
        return true;
    }
    return false;
}

std::string strip_option_dashes(const std::string& key) {
    size_t start = 0;
    while (start < key.size() && start < 2 && key[start] == '-') ++start;
    return key.substr(start);
}
