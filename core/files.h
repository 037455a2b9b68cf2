// Small file-system helpers for the programs: folders, whole-file reads, atomic text writes.
// Each returns false with *error set ("PATH: what failed: why") instead of throwing.
//
//   std::string error;
//   if (!make_dirs("runs/a/b", &error) || !write_file_atomic("runs/a/b/x.txt", text, &error)) ...
#pragma once
#include <string>

bool path_exists(const std::string& path);
// creates path and its missing parents (like mkdir -p)
bool make_dirs(const std::string& path, std::string* error);
// *text = the whole file
bool read_file(const std::string& path, std::string* text, std::string* error);
// writes PATH.tmp, then renames it to PATH, so a kill never leaves a half-written PATH
bool write_file_atomic(const std::string& path, const std::string& text, std::string* error);
