// Small text helpers for the generated MJCF and SVG: numbers printed so that they read back
// exactly, and printf-style appending to a growing document. Example:
//
//   std::string xml;
//   append_format(xml, "<geom pos=\"%s\" size=\"%s\"/>\n", vec3(1, 2, 0.5).c_str(), num(0.25).c_str());
#pragma once
#include <string>

// shortest "%g"-style text of v that parses back to the same double
std::string num(double v);
// "x y z" with num() per component
std::string vec3(double x, double y, double z);
// appends printf-formatted text to out
void append_format(std::string& out, const char* format, ...) __attribute__((format(printf, 2, 3)));
