#include "rl/report_plots.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "core/stats.h"
#include "core/svg.h"

namespace {

const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#17becf", "#7f7f7f"};

const char* method_colour(const std::string& method) {
    const std::vector<std::string>& names = method_names();
    const size_t i = size_t(std::find(names.begin(), names.end(), method) - names.begin());
    return kColours[i % (sizeof kColours / sizeof kColours[0])];
}

// a tick spacing of 1, 2 or 5 times a power of ten giving about `count` ticks over span
double tick_spacing(double span, int count) {
    const double raw = span / count;
    const double p = std::pow(10.0, std::floor(std::log10(raw)));
    for (double m : {1.0, 2.0, 5.0})
        if (m * p >= raw) return m * p;
    return 10 * p;
}

// 1500 -> "1.5k", 2000000 -> "2M"
std::string step_label(double v) {
    char buf[32];
    if (v >= 1e6) std::snprintf(buf, sizeof buf, "%gM", v / 1e6);
    else if (v >= 1e3) std::snprintf(buf, sizeof buf, "%gk", v / 1e3);
    else std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

struct CurvePoint {
    double step;
    BootstrapInterval success;
};

// a method's mean success per evaluation step over its runs, with the bootstrap interval
std::vector<CurvePoint> method_curve(const std::vector<const RunRecord*>& runs, const ReportOptions& o) {
    std::map<int64_t, std::vector<double>> by_step;
    for (const RunRecord* r : runs) {
        const int64_t every = std::max<int64_t>(r->config.eval_every, 1);
        for (const EvalRow& e : r->evals) by_step[(e.step + every / 2) / every * every].push_back(e.success_rate);
    }
    std::vector<CurvePoint> out;
    for (const auto& [step, values] : by_step) {
        CurvePoint p{double(step), {}};
        std::string error;
        stratified_bootstrap({values}, sample_mean, o.resamples, o.confidence, o.seed, &p.success, &error);
        out.push_back(p);
    }
    return out;
}

void text_at(SvgWriter& svg, double x, double y, const std::string& s, const char* anchor, double size = 12) {
    svg.open("text").attr("x", x).attr("y", y).attr("text-anchor", anchor).attr("font-size", size).text(s).close();
}

}  // namespace

std::string curves_svg(const std::string& task, const std::vector<const RunRecord*>& runs, const ReportOptions& o) {
    const double width = 760, height = 440, left = 70, right = 180, top = 44, bottom = 56;
    const double pw = width - left - right, ph = height - top - bottom;

    // the methods and their curves
    std::vector<std::string> methods;
    for (const RunRecord* r : runs)
        if (std::find(methods.begin(), methods.end(), r->config.method) == methods.end())
            methods.push_back(r->config.method);
    const std::vector<std::string>& order = method_names();
    std::stable_sort(methods.begin(), methods.end(), [&](const std::string& a, const std::string& b) {
        return std::find(order.begin(), order.end(), a) < std::find(order.begin(), order.end(), b);
    });
    std::vector<std::vector<CurvePoint>> curves;
    std::vector<int> run_counts;
    double max_step = 1;
    for (const std::string& m : methods) {
        std::vector<const RunRecord*> mine;
        for (const RunRecord* r : runs)
            if (r->config.method == m) mine.push_back(r);
        curves.push_back(method_curve(mine, o));
        run_counts.push_back(int(mine.size()));
        for (const CurvePoint& p : curves.back()) max_step = std::max(max_step, p.step);
    }
    const auto px = [&](double step) { return left + pw * step / max_step; };
    const auto py = [&](double success) { return top + ph * (1 - std::clamp(success, 0.0, 1.0)); };

    SvgWriter svg(width, height);
    svg.open("rect").attr("width", width).attr("height", height).attr("fill", "white").close();
    svg.open("g").attr("font-family", "sans-serif").attr("fill", "#222222");
    text_at(svg, left + pw / 2, 24, task + ": evaluation success rate (mean over runs, shaded " +
                                        svg_number(100 * o.confidence) + "% bootstrap CI)", "middle", 14);

    // grid, ticks and axis labels
    svg.open("g").attr("stroke", "#dddddd").attr("stroke-width", 1);
    const double dx = tick_spacing(max_step, 6);
    for (double s = 0; s <= max_step * 1.0001; s += dx)
        svg.open("line").attr("x1", px(s)).attr("x2", px(s)).attr("y1", top).attr("y2", top + ph).close();
    for (int k = 0; k <= 5; ++k)
        svg.open("line").attr("x1", left).attr("x2", left + pw).attr("y1", py(0.2 * k)).attr("y2", py(0.2 * k)).close();
    svg.close();
    for (double s = 0; s <= max_step * 1.0001; s += dx) text_at(svg, px(s), top + ph + 18, step_label(s), "middle");
    for (int k = 0; k <= 5; ++k) text_at(svg, left - 8, py(0.2 * k) + 4, svg_number(0.2 * k), "end");
    svg.open("rect").attr("x", left).attr("y", top).attr("width", pw).attr("height", ph).attr("fill", "none")
        .attr("stroke", "#444444").close();
    text_at(svg, left + pw / 2, height - 14, "environment steps", "middle", 13);
    svg.open("text").attr("transform", "translate(20 " + svg_number(top + ph / 2) + ") rotate(-90)")
        .attr("text-anchor", "middle").attr("font-size", 13).text("success rate").close();

    // one band and one line per method
    for (size_t m = 0; m < methods.size(); ++m) {
        const std::vector<CurvePoint>& c = curves[m];
        std::vector<double> band, line;
        for (const CurvePoint& p : c) band.push_back(px(p.step)), band.push_back(py(p.success.hi));
        for (size_t k = c.size(); k-- > 0;) band.push_back(px(c[k].step)), band.push_back(py(c[k].success.lo));
        for (const CurvePoint& p : c) line.push_back(px(p.step)), line.push_back(py(p.success.estimate));
        const char* colour = method_colour(methods[m]);
        svg.open("polygon").attr("points", SvgWriter::points(band)).attr("fill", colour).attr("fill-opacity", 0.18)
            .attr("stroke", "none").close();
        svg.open("polyline").attr("points", SvgWriter::points(line)).attr("fill", "none").attr("stroke", colour)
            .attr("stroke-width", 2).close();
    }

    // legend
    for (size_t m = 0; m < methods.size(); ++m) {
        const double y = top + 12 + 22 * double(m), x = left + pw + 16;
        svg.open("rect").attr("x", x).attr("y", y - 9).attr("width", 22).attr("height", 10)
            .attr("fill", method_colour(methods[m])).attr("fill-opacity", 0.35).close();
        svg.open("line").attr("x1", x).attr("x2", x + 22).attr("y1", y - 4).attr("y2", y - 4)
            .attr("stroke", method_colour(methods[m])).attr("stroke-width", 2).close();
        text_at(svg, x + 28, y, methods[m] + " (" + std::to_string(run_counts[m]) + " runs)", "start");
    }
    return svg.finish();
}

void trace_segments(const EvalTrace& trace, int c, std::vector<double>* subgoals, std::vector<double>* reached) {
    subgoals->clear();
    reached->clear();
    const size_t T = trace.achieved.size() / 2;
    c = std::max(c, 1);
    for (size_t t = 1; t <= T; ++t) {
        if (t % size_t(c) != 0 && t != T) continue;
        // the segment's subgoal is the one active at its last step
        subgoals->push_back(trace.subgoal[2 * (t - 1)]);
        subgoals->push_back(trace.subgoal[2 * (t - 1) + 1]);
        reached->push_back(trace.achieved[2 * (t - 1)]);
        reached->push_back(trace.achieved[2 * (t - 1) + 1]);
    }
}

std::string subgoals_svg(const std::string& task, const TaskMap& map, const std::vector<const RunRecord*>& traced,
                         const std::vector<int>& periods) {
    const double side = 420, margin = 12, head = 56, foot = 40;
    const MapRect& b = map.bounds;
    const double w = std::max(b.x1 - b.x0, 1e-9), h = std::max(b.y1 - b.y0, 1e-9);
    const double scale = (side - 2 * margin) / std::max(w, h);
    const double panel_w = w * scale + 2 * margin, panel_h = h * scale + 2 * margin;
    const size_t panels = std::max<size_t>(traced.size(), 1);
    const double width = std::max(panel_w * double(panels), 520.0), height = head + panel_h + foot;

    SvgWriter svg(width, height);
    svg.open("rect").attr("width", width).attr("height", height).attr("fill", "white").close();
    svg.open("g").attr("font-family", "sans-serif").attr("fill", "#222222");
    text_at(svg, width / 2, 22, task + ": one evaluation episode, generated subgoals and the points reached", "middle",
            14);

    for (size_t p = 0; p < panels; ++p) {
        const double ox = double(p) * panel_w, oy = head;
        const auto X = [&](double x) { return ox + margin + (x - b.x0) * scale; };
        const auto Y = [&](double y) { return oy + margin + (b.y1 - y) * scale; };
        const auto rect = [&](const MapRect& r, const char* fill) {
            svg.open("rect").attr("x", X(r.x0)).attr("y", Y(r.y1)).attr("width", (r.x1 - r.x0) * scale)
                .attr("height", (r.y1 - r.y0) * scale).attr("fill", fill).close();
        };
        // the task: floor, chasms, walls, blocks, starts, goal with its radius
        rect(b, "#f4f4ee");
        for (const MapRect& r : map.chasms) rect(r, "#202020");
        for (const MapRect& r : map.walls) rect(r, "#888888");
        for (const MapRect& r : map.blocks) rect(r, "#d03030");
        for (size_t k = 0; k + 1 < map.starts.size(); k += 2)
            svg.open("circle").attr("cx", X(map.starts[k])).attr("cy", Y(map.starts[k + 1])).attr("r", 4)
                .attr("fill", "#30a030").close();
        svg.open("circle").attr("cx", X(map.goal[0])).attr("cy", Y(map.goal[1])).attr("r", map.goal_radius * scale)
            .attr("fill", "#3060d0").attr("fill-opacity", 0.15).attr("stroke", "#3060d0")
            .attr("stroke-dasharray", "4 3").close();

        if (traced.empty()) {
            text_at(svg, ox + panel_w / 2, head - 10, "no eval_trace.csv in any run: map only", "middle");
            continue;
        }
        const RunRecord& run = *traced[p];
        text_at(svg, ox + panel_w / 2, head - 10,
                run.config.method + ", seed " + std::to_string(run.config.seed) + ", eval at step " +
                    std::to_string(run.trace.eval_step),
                "middle");
        // the path, then each subgoal joined to the point reached
        std::vector<double> path;
        for (size_t k = 0; k + 1 < run.trace.achieved.size(); k += 2)
            path.push_back(X(run.trace.achieved[k])), path.push_back(Y(run.trace.achieved[k + 1]));
        svg.open("polyline").attr("points", SvgWriter::points(path)).attr("fill", "none").attr("stroke", "#1f77b4")
            .attr("stroke-width", 1.5).close();
        std::vector<double> goals, reached;
        trace_segments(run.trace, periods[p], &goals, &reached);
        for (size_t k = 0; k + 1 < goals.size(); k += 2) {
            const double gx = X(goals[k]), gy = Y(goals[k + 1]), rx = X(reached[k]), ry = Y(reached[k + 1]);
            svg.open("line").attr("x1", gx).attr("y1", gy).attr("x2", rx).attr("y2", ry).attr("stroke", "#ff7f0e")
                .attr("stroke-width", 1).attr("stroke-dasharray", "3 2").close();
            svg.open("rect").attr("x", gx - 3.5).attr("y", gy - 3.5).attr("width", 7).attr("height", 7)
                .attr("fill", "#ff7f0e").attr("transform", "rotate(45 " + svg_number(gx) + " " + svg_number(gy) + ")")
                .close();
            svg.open("circle").attr("cx", rx).attr("cy", ry).attr("r", 3).attr("fill", "#1f77b4").close();
        }
    }

    // legend
    const double ly = head + panel_h + 24;
    svg.open("polyline").attr("points", SvgWriter::points({12, ly - 4, 40, ly - 4})).attr("stroke", "#1f77b4")
        .attr("stroke-width", 1.5).attr("fill", "none").close();
    text_at(svg, 46, ly, "path", "start");
    svg.open("rect").attr("x", 96).attr("y", ly - 8).attr("width", 7).attr("height", 7).attr("fill", "#ff7f0e").close();
    text_at(svg, 110, ly, "subgoal", "start");
    svg.open("circle").attr("cx", 180).attr("cy", ly - 4).attr("r", 3).attr("fill", "#1f77b4").close();
    text_at(svg, 188, ly, "reached after c steps", "start");
    svg.open("circle").attr("cx", 352).attr("cy", ly - 4).attr("r", 4).attr("fill", "#30a030").close();
    text_at(svg, 360, ly, "start", "start");
    svg.open("circle").attr("cx", 408).attr("cy", ly - 4).attr("r", 5).attr("fill", "#3060d0")
        .attr("fill-opacity", 0.3).close();
    text_at(svg, 418, ly, "goal", "start");
    return svg.finish();
}
