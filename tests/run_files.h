// Reading a run folder's files in the training tests: a whole file, a CSV without its timing
// columns (so runs compare apart from wall time), and one CSV column by name.
#pragma once
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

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

// the cells of the column named name, row by row (the header excluded)
inline std::vector<std::string> csv_column(const std::string& csv, const std::string& name) {
    std::istringstream in(csv);
    std::string line, cell;
    std::getline(in, line);
    std::istringstream header(line);
    int column = -1;
    for (int k = 0; std::getline(header, cell, ','); ++k)
        if (cell == name) column = k;
    CHECK(column >= 0);
    std::vector<std::string> cells;
    while (std::getline(in, line)) {
        std::istringstream row(line);
        for (int k = 0; k <= column; ++k) CHECK(bool(std::getline(row, cell, ',')));
        cells.push_back(cell);
    }
    return cells;
}
