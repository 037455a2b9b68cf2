// The pictures of bin/report, written with core/svg.h:
//   curves_svg    success rate vs environment steps for each method of one task: the mean over
//                 runs as a line with its bootstrap interval shaded, axes, ticks and a legend;
//   subgoals_svg  the task from above (env/task_map.h) with one evaluation episode per method:
//                 the path, each generated subgoal, the point reached c steps later, and a line
//                 between the two (its length is the reachability distance).
//
//   std::vector<const RunRecord*> runs = ...;   // the runs of one task
//   write(curves_svg("Point Maze", runs, options));
#pragma once
#include <string>
#include <vector>

#include "env/task_map.h"
#include "rl/report_runs.h"
#include "rl/report_table.h"

// one line per method (in bin/train's method order); evaluations are grouped by step rounded to
// the run's eval_every
std::string curves_svg(const std::string& task, const std::vector<const RunRecord*>& runs,
                       const ReportOptions& options);

// one panel per entry of traced (runs with has_trace), each with the manager period c of that
// run (periods, one per run); with no traced run, the map alone and a note saying so
std::string subgoals_svg(const std::string& task, const TaskMap& map, const std::vector<const RunRecord*>& traced,
                         const std::vector<int>& periods);

// the reached points of a trace with manager period c: achieved (x, y) at steps c, 2c, ... and at
// the last step; subgoals (x, y) active at those segments, in the same order. (n x 2) each
void trace_segments(const EvalTrace& trace, int c, std::vector<double>* subgoals, std::vector<double>* reached);
