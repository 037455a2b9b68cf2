// Strict parsing of option values: the whole string must be the value, finite, in range.
// Every function returns false (leaving *out unchanged) on anything else, so callers can print
// one clear message about the flag.
//
//   double lr;
//   if (!parse_double("3e-4", &lr)) ...
#pragma once
#include <cstdint>
#include <string>

bool parse_double(const std::string& text, double* out);    // finite decimal or exponent form
bool parse_int64(const std::string& text, int64_t* out);    // decimal, optional sign
bool parse_uint64(const std::string& text, uint64_t* out);  // decimal, no sign
bool parse_bool(const std::string& text, bool* out);        // 1/0, true/false, on/off, yes/no

// an option key without its leading "-" or "--" ("--seed" -> "seed")
std::string strip_option_dashes(const std::string& key);
