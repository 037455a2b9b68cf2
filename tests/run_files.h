// Reading a run folder's files in the training tests: a whole file, and a CSV without its
// timing columns (so runs compare apart from wall time).
#pragma once
#include <fstream>
#include <sstream>
#include <string>

#include "tests/check.h"

// the file's bytes ("" if it cannot be read)
inline std::string read_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// the CSV without its last n_drop columns (the timing ones)
inline std::string without_last_columns(const std::string& csv, int n_drop) {
    std::istringstream in(csv);
    std::string line, out;
    while (std::getline(in, line)) {
        for (int k = 0; k < n_drop; ++k) {
            const size_t comma = line.rfind(',');
            CHECK(comma != std::string::npos);
            line.erase(comma);
        }
        out += line + "\n";
    }
    return out;
}
