// A small SVG document writer: nested elements with escaped attributes and text, numbers in a
// fixed short form, so pictures need no plotting dependency. Example:
//
//   SvgWriter svg(400, 300);                       // <svg width height viewBox xmlns>
//   svg.open("g").attr("font-family", "sans-serif");
//   svg.open("rect").attr("x", 10).attr("y", 10).attr("width", 50).attr("height", 20).close();
//   svg.open("text").attr("x", 10).attr("y", 50).text("a < b & c").close();
//   svg.close();                                   // </g>
//   std::string doc = svg.finish();                // closes what is still open
#pragma once
#include <string>
#include <vector>

// text with &, <, >, " and ' replaced by their XML entities
std::string xml_escape(const std::string& text);

class SvgWriter {
public:
    SvgWriter(double width, double height);   // pixels; the viewBox is 0 0 width height

    SvgWriter& open(const std::string& tag);  // starts a child of the innermost open element
    SvgWriter& attr(const std::string& name, const std::string& value);   // value escaped
    SvgWriter& attr(const std::string& name, const char* value) { return attr(name, std::string(value)); }
    SvgWriter& attr(const std::string& name, double value);               // "%.2f", trailing zeros cut
    SvgWriter& text(const std::string& content);                          // escaped character data
    SvgWriter& close();                       // ends the innermost open element
    std::string finish();                     // closes every open element, returns the document

    // "x1,y1 x2,y2 ..." for a polyline or polygon; xy (n x 2) row-major
    static std::string points(const std::vector<double>& xy);

private:
    void end_start_tag();

    std::string doc_;
    std::vector<std::string> open_;   // tags not yet closed, outermost first
    bool in_start_tag_ = false;       // the innermost start tag still takes attributes
    bool has_content_ = false;        // the innermost element has children or text
};

// a number as SVG text: two decimals, trailing zeros and a trailing point removed
std::string svg_number(double v);
