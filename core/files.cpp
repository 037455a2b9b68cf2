#include "core/files.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <sys/stat.h>

bool path_exists(const std::string& path) {
    struct stat st;
    return stat(path.c_str(), &st) == 0;
}

bool make_dirs(const std::string& path, std::string* error) {
    for (size_t i = 1; i <= path.size(); ++i) {
        if (i < path.size() && path[i] != '/') continue;
        const std::string part = path.substr(0, i);
        if (mkdir(part.c_str(), 0755) == 0) continue;
        if (errno != EEXIST) {
            *error = part + ": cannot create the folder: " + std::strerror(errno);
            return false;
        }
        // EEXIST is fine for a folder, not for a file of that name (mkdir -p refuses it too)
        struct stat st;
        if (stat(part.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
            *error = part + ": cannot create the folder: it exists and is not a folder";
            return false;
        }
    }
    return true;
}

bool read_file(const std::string& path, std::string* text, std::string* error) {
    FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) {
        *error = path + ": cannot read: " + std::strerror(errno);
        return false;
    }
    text->clear();
    char buf[65536];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text->append(buf, n);
    const bool ok = !std::ferror(f);
    std::fclose(f);
    if (!ok) *error = path + ": read error";
    return ok;
}

bool write_file_atomic(const std::string& path, const std::string& text, std::string* error) {
    const std::string tmp = path + ".tmp";
    FILE* f = std::fopen(tmp.c_str(), "wb");
    bool ok = f && std::fwrite(text.data(), 1, text.size(), f) == text.size();
    ok = f && std::fclose(f) == 0 && ok;
    if (ok && std::rename(tmp.c_str(), path.c_str()) == 0) return true;
    *error = path + ": cannot write: " + std::strerror(errno);
    std::remove(tmp.c_str());
    return false;
}
