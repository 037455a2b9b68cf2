#include "env/svg_map.h"

#include "env/text_format.h"

#include <algorithm>

namespace {

constexpr double picture_pixels = 640;   // the longer side
constexpr double margin_pixels = 10;

// world to pixel coordinates
struct Frame {
    double x0, y1, scale;
    double px(double x) const { return margin_pixels + (x - x0) * scale; }
    double py(double y) const { return margin_pixels + (y1 - y) * scale; }
};

void rect(std::string& svg, const Frame& f, const MapRect& r, const char* style) {
    append_format(svg, "  <rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" %s/>\n", f.px(r.x0), f.py(r.y1),
                  (r.x1 - r.x0) * f.scale, (r.y1 - r.y0) * f.scale, style);
}

}  // namespace

std::string svg_map(const TaskMap& map, const std::vector<std::vector<double>>& trajectories) {
    const MapRect& b = map.bounds;
    const double w = b.x1 - b.x0, h = b.y1 - b.y0;
    const Frame f{b.x0, b.y1, (picture_pixels - 2 * margin_pixels) / std::max(w, h)};
    const double width = w * f.scale + 2 * margin_pixels, height = h * f.scale + 2 * margin_pixels;

    std::string svg;
    append_format(svg,
                  "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" "
                  "viewBox=\"0 0 %.2f %.2f\">\n",
                  width, height, width, height);
    rect(svg, f, b, "fill=\"#f4f4ee\"");

    // the maze
    for (const MapRect& r : map.chasms) rect(svg, f, r, "fill=\"#202020\"");
    for (const MapRect& r : map.walls) rect(svg, f, r, "fill=\"#777777\" stroke=\"#555555\" stroke-width=\"0.5\"");
    for (const MapRect& r : map.blocks) rect(svg, f, r, "fill=\"#d03030\" fill-opacity=\"0.8\"");

    // trajectories, each in its own colour, with a dot at the end
    static const char* colours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf"};
    for (size_t t = 0; t < trajectories.size(); ++t) {
        const std::vector<double>& p = trajectories[t];
        if (p.size() < 2) continue;
        const char* colour = colours[t % (sizeof colours / sizeof colours[0])];
        svg += "  <polyline fill=\"none\" stroke-width=\"1.5\" stroke-opacity=\"0.8\" stroke=\"";
        svg += colour;
        svg += "\" points=\"";
        for (size_t k = 0; k + 1 < p.size(); k += 2) append_format(svg, "%.2f,%.2f ", f.px(p[k]), f.py(p[k + 1]));
        svg += "\"/>\n";
        const size_t last = (p.size() / 2 - 1) * 2;
        append_format(svg, "  <circle cx=\"%.2f\" cy=\"%.2f\" r=\"2.5\" fill=\"%s\"/>\n", f.px(p[last]),
                      f.py(p[last + 1]), colour);
    }

    // starts and the goal
    for (size_t k = 0; k + 1 < map.starts.size(); k += 2)
        append_format(svg, "  <circle cx=\"%.2f\" cy=\"%.2f\" r=\"4\" fill=\"#30a030\"/>\n", f.px(map.starts[k]),
                      f.py(map.starts[k + 1]));
    append_format(svg,
                  "  <circle cx=\"%.2f\" cy=\"%.2f\" r=\"%.2f\" fill=\"#3060d0\" fill-opacity=\"0.15\" "
                  "stroke=\"#3060d0\" stroke-dasharray=\"4 3\"/>\n",
                  f.px(map.goal[0]), f.py(map.goal[1]), map.goal_radius * f.scale);
    append_format(svg, "  <circle cx=\"%.2f\" cy=\"%.2f\" r=\"4\" fill=\"#3060d0\"/>\n", f.px(map.goal[0]),
                  f.py(map.goal[1]));
    svg += "</svg>\n";
    return svg;
}
