#include "core/svg.h"

#include <cmath>
#include <cstdio>

std::string xml_escape(const std::string& text) {
    std::string out;
    out.reserve(text.size());
    for (char ch : text) {
        switch (ch) {
        case '&': out += "&amp;"; break;
        case '<': out += "&lt;"; break;
        case '>': out += "&gt;"; break;
        case '"': out += "&quot;"; break;
        case '\'': out += "&apos;"; break;
        default: out += ch;
        }
    }
    return out;
}

std::string svg_number(double v) {
    if (!std::isfinite(v)) v = 0;
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.2f", v);
    std::string s = buf;
    // cut trailing zeros and point, and print -0 as 0
    while (!s.empty() && s.back() == '0') s.pop_back();
    if (!s.empty() && s.back() == '.') s.pop_back();
    if (s == "-0" || s.empty()) s = "0";
    return s;
}

SvgWriter::SvgWriter(double width, double height) {
    doc_ = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
    open("svg").attr("xmlns", "http://www.w3.org/2000/svg").attr("width", width).attr("height", height);
    attr("viewBox", "0 0 " + svg_number(width) + " " + svg_number(height));
}

void SvgWriter::end_start_tag() {
    if (!in_start_tag_) return;
    doc_ += ">";
    in_start_tag_ = false;
}

SvgWriter& SvgWriter::open(const std::string& tag) {
    end_start_tag();
    if (!open_.empty()) {
        has_content_ = true;
        doc_ += "\n" + std::string(2 * open_.size(), ' ');
    }
    doc_ += "<" + tag;
    open_.push_back(tag);
    in_start_tag_ = true;
    has_content_ = false;
    return *this;
}

SvgWriter& SvgWriter::attr(const std::string& name, const std::string& value) {
    if (in_start_tag_) doc_ += " " + name + "=\"" + xml_escape(value) + "\"";
    return *this;
}

SvgWriter& SvgWriter::attr(const std::string& name, double value) { return attr(name, svg_number(value)); }

SvgWriter& SvgWriter::text(const std::string& content) {
    end_start_tag();
    doc_ += xml_escape(content);
    return *this;
}

SvgWriter& SvgWriter::close() {
    if (open_.empty()) return *this;
    const std::string tag = open_.back();
    open_.pop_back();
    if (in_start_tag_) {
        doc_ += "/>";
        in_start_tag_ = false;
    } else {
        if (has_content_) doc_ += "\n" + std::string(2 * open_.size(), ' ');
        doc_ += "</" + tag + ">";
    }
    // the parent now has content
    has_content_ = true;
    return *this;
}

std::string SvgWriter::finish() {
    while (!open_.empty()) close();
    doc_ += "\n";
    return doc_;
}

std::string SvgWriter::points(const std::vector<double>& xy) {
    std::string out;
    for (size_t k = 0; k + 1 < xy.size(); k += 2) {
        if (!out.empty()) out += ' ';
        out += svg_number(xy[k]) + "," + svg_number(xy[k + 1]);
    }
    return out;
}
