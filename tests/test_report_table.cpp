// bin/report's table (rl/report_table.h) on a small synthetic runs folder whose answer is worked
// out by hand: per-run scores at the budget, IQM, short runs, published values, reachability,
// subgoal length and saturation (from the runs that record them), overhead fields, the Markdown and CSV rows, and the two pictures parsed back as XML.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <sys/stat.h>
#include <vector>

#include "rl/report_plots.h"
#include "rl/report_runs.h"
#include "rl/report_table.h"
#include "tests/check.h"
#include "tests/xml_reader.h"

namespace {

void write(const std::string& path, const std::string& text) {
    std::ofstream out(path, std::ios::trunc);
    out << text;
    CHECK(bool(out));
}

// a run folder with eval rows (step, success, reachability) or, when every row has five,
// (step, success, reachability, subgoal_length, subgoal_saturated) as bin/train writes now
void make_run(const std::string& root, const std::string& method, int seed,
              const std::vector<std::vector<double>>& evals, bool extras) {
    TrainConfig cfg;
    cfg.task.name = "PointMaze";
    cfg.method = method;
    cfg.seed = uint64_t(seed);
    cfg.eval_every = 1000;
    const std::string dir = root + "/PointMaze-" + method + "-seed" + std::to_string(seed);
    CHECK(mkdir(dir.c_str(), 0755) == 0);
    write(dir + "/config.txt", train_config_text(cfg));
    const bool subgoal_columns = evals[0].size() == 5;
    std::string csv = std::string("step,success_rate,mean_return,mean_final_distance,reachability,") +
                      (subgoal_columns ? "subgoal_length,subgoal_saturated," : "") + "wall_seconds\n";
    for (const auto& e : evals) {
        CHECK(e.size() == evals[0].size());
        csv += std::to_string(int(e[0])) + "," + std::to_string(e[1]) + ",-1,2," + std::to_string(e[2]) + ",";
        if (subgoal_columns) csv += std::to_string(e[3]) + "," + std::to_string(e[4]) + ",";
        csv += "0.5\n";
    }
    write(dir + "/eval.csv", csv);
    write(dir + "/train.csv", "step,episodes,steps_per_s,wall_seconds\n1000,2,100,1\n2000,4,300,2\n");
    if (!extras) return;
    write(dir + "/sweep.txt", "# by bin/sweep\nsteps = 5000\npeak_rss_kb = 2048\n");
    write(dir + "/timing.csv", "step,high_decisions,high_decision_seconds\n1000,10,0.01\n2000,40,0.08\n");
    // 5 steps with c = 2: segments end at t = 2, 4 and 5
    write(dir + "/eval_trace.csv",
          "eval_step,t,achieved_x,achieved_y,subgoal_x,subgoal_y\n"
          "1000,1,9,9,9,9\n"
          "2000,1,0.5,0,1,0\n2000,2,1,0,1,0\n2000,3,1.5,0.5,2,1\n2000,4,2,1,2,1\n2000,5,2,2,2,3\n");
}

const ReportCell& cell(const Report& rep, const std::string& method) {
    for (const ReportCell& c : rep.cells)
        if (c.method == method) return c;
    CHECK(false);
    return rep.cells[0];
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

XmlElement parse_svg(const std::string& doc) {
    XmlElement root;
    std::string error;
    XmlReader reader;
    if (!reader.parse(doc, &root, &error)) std::fprintf(stderr, "%s\n", error.c_str());
    CHECK(error.empty());
    CHECK(root.name == "svg");
    return root;
}

}  // namespace

int main() {
    char tmpl[] = "/tmp/test_report_table.XXXXXX";
    CHECK(mkdtemp(tmpl) != nullptr);
    const std::string root = tmpl;

    // hidi: scores at 4000 (mean of the evaluations at 2000, 3000, 4000) 0.4, 0.6, 1.0, 0.1
    // hidi seed 1 and hiro seed 2 record the subgoal columns: at 4000, lengths 4 and 12, at the
    // bound 0.4 and 0.9 (means of the same three evaluations)
    make_run(root, "hidi", 1,
             {{1000, 0, 1, 9, 0}, {2000, 0.2, 1, 2, 0.5}, {3000, 0.4, 1, 4, 0.5}, {4000, 0.6, 1, 6, 0.2},
              {5000, 1, 9, 9, 0}},
             true);
    make_run(root, "hidi", 2, {{1000, 0, 2}, {2000, 0.6, 2}, {3000, 0.6, 2}, {4000, 0.6, 2}, {5000, 1, 9}}, false);
    make_run(root, "hidi", 3, {{1000, 0, 3}, {2000, 1, 3}, {3000, 1, 3}, {4000, 1, 3}}, false);
    make_run(root, "hidi", 4, {{1000, 0, 4}, {2000, 0, 4}, {3000, 0, 4}, {4020, 0.3, 4}}, false);
    // a run that stopped early: not counted at 4000
    make_run(root, "hidi", 5, {{1000, 0.5, 7}, {2000, 0.5, 7}}, false);
    // hiro: scores 0.1 and 0.3
    make_run(root, "hiro", 1, {{2000, 0, 5}, {3000, 0, 5}, {4000, 0.3, 5}}, false);
    make_run(root, "hiro", 2, {{2000, 0.3, 6, 10, 1}, {3000, 0.3, 6, 12, 1}, {4000, 0.3, 6, 14, 0.7}}, false);

    const std::vector<RunRecord> runs = read_runs(root);
    CHECK(runs.size() == 7);
    CHECK(task_label(runs[0].config.task) == "Point Maze");
    CHECK(runs[0].peak_rss_kb == 2048);
    CHECK_NEAR(runs[0].decision_ms, 2.0, 1e-12);   // 0.08 s / 40 decisions
    CHECK_NEAR(runs[0].steps_per_s, 200, 1e-12);
    CHECK(runs[0].has_trace && runs[0].trace.eval_step == 2000 && runs[0].trace.achieved.size() == 10);

    ReportOptions opt;
    opt.at = 4000;
    const Report rep = build_report(runs, opt);
    CHECK(rep.tasks.size() == 1 && rep.methods.size() == 2 && rep.methods[0] == "hidi");
    const ReportCell& hidi = cell(rep, "hidi");
    CHECK(hidi.runs == 4 && hidi.short_runs == 1);
    CHECK_NEAR(hidi.iqm.estimate, 0.5, 1e-12);     // middle two of {0.1, 0.4, 0.6, 1.0}
    CHECK(hidi.iqm.lo >= 0.1 - 1e-12 && hidi.iqm.lo <= 0.5 && hidi.iqm.hi >= 0.5 && hidi.iqm.hi <= 1.0 + 1e-12);
    CHECK_NEAR(hidi.reachability.value.estimate, 2.5, 1e-12);
    CHECK(hidi.subgoal_length.runs == 1 && hidi.subgoal_saturated.runs == 1);   // the one run recording them
    CHECK_NEAR(hidi.subgoal_length.value.estimate, 4.0, 1e-12);
    CHECK_NEAR(hidi.subgoal_saturated.value.estimate, 0.4, 1e-12);
    CHECK(hidi.peak_rss_mb.runs == 1);
    CHECK_NEAR(hidi.peak_rss_mb.value.estimate, 2.0, 1e-12);
    CHECK(hidi.published == "1.000 [1.000, 1.000]");
    const ReportCell& hiro = cell(rep, "hiro");
    CHECK(hiro.runs == 2 && hiro.short_runs == 0);
    CHECK_NEAR(hiro.iqm.estimate, 0.2, 1e-12);
    CHECK(hiro.published == "0.779 [0.754, 0.806]");
    CHECK(hiro.decision_ms.runs == 0);
    CHECK(hiro.subgoal_length.runs == 1);
    CHECK_NEAR(hiro.subgoal_length.value.estimate, 12.0, 1e-12);
    CHECK_NEAR(hiro.subgoal_saturated.value.estimate, 0.9, 1e-12);
    CHECK(rep.aggregates.empty());   // one task only

    // the default budget is the smallest last evaluation step of the task (2000 here)
    const Report by_default = build_report(runs, ReportOptions());
    CHECK(cell(by_default, "hidi").at == 2000 && cell(by_default, "hidi").runs == 5);
    CHECK_NEAR(cell(by_default, "hidi").scores[0], 0.1, 1e-12);    // mean of 0 and 0.2

    const std::string md = report_markdown(rep, "bin/report " + root + " --at 4000");
    CHECK(contains(md, "| Point Maze | hidi | 4000 | 4 | 1 | 0.500 ["));
    CHECK(contains(md, "| 1.000 [1.000, 1.000] |"));
    CHECK(contains(md, "| Point Maze | hiro | 4000 | 2 | 0 | 0.200 ["));
    CHECK(contains(md, "| Point Maze | hidi | 4 | 2.500 ["));
    CHECK(contains(md, "| 4.00 [4.00, 4.00] | 0.40 [0.40, 0.40] |"));
    CHECK(contains(md, "--at 4000`"));
    const std::string csv = report_csv(rep);
    CHECK(contains(csv, "\nPoint Maze,hidi,4000,4,1,0.500000,"));
    CHECK(contains(csv, ",\"0.779 [0.754, 0.806]\",5.500000,"));
    CHECK(contains(csv, ",12.000000,0.900000,"));

    // the pictures: one band and one line per method; the subgoal panel has 3 segments
    std::vector<const RunRecord*> all;
    for (const RunRecord& r : runs) all.push_back(&r);
    const XmlElement curves = parse_svg(curves_svg("Point Maze", all, opt));
    std::vector<const XmlElement*> polylines, polygons, texts;
    find_elements(curves, "polyline", &polylines);
    find_elements(curves, "polygon", &polygons);
    find_elements(curves, "text", &texts);
    CHECK(polylines.size() == 2 && polygons.size() == 2);
    bool legend = false;
    for (const XmlElement* t : texts) legend |= t->text == "hidi (5 runs)";
    CHECK(legend);

    std::vector<double> goals, reached;
    trace_segments(runs[0].trace, 2, &goals, &reached);
    CHECK((goals == std::vector<double>{1, 0, 2, 1, 2, 3}));
    CHECK((reached == std::vector<double>{1, 0, 2, 1, 2, 2}));
    TaskMap map;
    map.bounds = {0, 0, 4, 4};
    map.walls.push_back({1, 1, 2, 2});
    const XmlElement pic = parse_svg(subgoals_svg("Point Maze", map, {&runs[0]}, {2}));
    std::vector<const XmlElement*> lines;
    find_elements(pic, "line", &lines);
    CHECK(lines.size() == 3);   // subgoal -> reached, one per segment
    parse_svg(subgoals_svg("Point Maze", map, {}, {}));   // map only

    std::system(("rm -rf " + root).c_str());
    return 0;
}
