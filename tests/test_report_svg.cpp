// The SVG writer (core/svg.h): documents parse back as well-formed XML with the elements,
// attributes and escaped text that were written.
#include <string>
#include <vector>

#include "core/svg.h"
#include "tests/check.h"
#include "tests/xml_reader.h"

int main() {
    CHECK(xml_escape("a<b & \"c\" 'd' >") == "a&lt;b &amp; &quot;c&quot; &apos;d&apos; &gt;");
    CHECK(svg_number(1.0) == "1");
    CHECK(svg_number(2.5) == "2.5");
    CHECK(svg_number(-0.001) == "0");
    CHECK(svg_number(12.345) == "12.35" || svg_number(12.345) == "12.34");   // binary rounding of .345
    CHECK(svg_number(-3.10) == "-3.1");
    CHECK(SvgWriter::points({1, 2, 3.5, 4}) == "1,2 3.5,4");

    SvgWriter svg(300, 200);
    svg.open("g").attr("font-family", "sans-serif");
    svg.open("rect").attr("x", 10).attr("y", 20).attr("width", 30).attr("height", 40).attr("fill", "#ff0000").close();
    svg.open("text").attr("x", 5).attr("y", 6).attr("title", "x<\"y\">&z").text("Ant Maze (U) & <b> 'q'").close();
    svg.open("g");   // an empty group, left open: finish() closes it and the outer group
    svg.open("polyline").attr("points", SvgWriter::points({0, 0, 1, 1})).close();
    const std::string doc = svg.finish();

    XmlElement root;
    std::string error;
    XmlReader reader;
    if (!reader.parse(doc, &root, &error)) {
        std::fprintf(stderr, "%s\n%s", error.c_str(), doc.c_str());
        CHECK(false);
    }
    CHECK(root.name == "svg");
    CHECK(root.attrs.at("xmlns") == "http://www.w3.org/2000/svg");
    CHECK(root.attrs.at("width") == "300" && root.attrs.at("height") == "200");
    CHECK(root.attrs.at("viewBox") == "0 0 300 200");
    CHECK(root.children.size() == 1 && root.children[0].name == "g");
    const XmlElement& g = root.children[0];
    CHECK(g.children.size() == 3);
    CHECK(g.children[0].name == "rect" && g.children[0].attrs.at("height") == "40");
    CHECK(g.children[1].name == "text");
    CHECK(g.children[1].attrs.at("title") == "x<\"y\">&z");
    CHECK(g.children[1].text == "Ant Maze (U) & <b> 'q'");
    CHECK(g.children[2].name == "g" && g.children[2].children.size() == 1);
    CHECK(g.children[2].children[0].attrs.at("points") == "0,0 1,1");

    // the reader itself refuses broken documents, so the checks above can fail
    CHECK(!reader.parse("<svg><g></svg>", &root, &error));
    CHECK(!reader.parse("<svg a=\"1 & 2\"/>", &root, &error));
    CHECK(!reader.parse("<svg>a < b</svg>", &root, &error));
    return 0;
}
