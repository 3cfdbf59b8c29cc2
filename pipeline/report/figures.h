#pragma once

// The report's comparison plots (the paper's Figs. 13–16) through pipeline/plot.

#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/plot/plot.h"
#include "pipeline/report/run_data.h"
#include "pipeline/report/stats.h"

namespace semexp::report {

struct FigureRef {
  std::string id;       // e.g. "Fig. 13"
  std::string name;     // file stem in the figures directory
  std::string caption;  // one sentence
};

// Per iteration, the mean over a group's runs of `value(run, i)` and its 95 % band; a run that
// ended early keeps its last value (its map no longer changes). x = iteration numbers.
struct MeanSeries {
  std::vector<double> x, mean, low, high;
};
// PaperCoverage in % after iteration row `index` (a MeanOverRuns value).
double CoveragePercent(const RunData& run, size_t index, const void* arg);

MeanSeries MeanOverRuns(const Group& group,
                        double (*value)(const RunData& run, size_t index, const void* arg),
                        const void* arg);

// Writes into `dir`: coverage of every configuration without an interest set (Fig. 13); with
// interest configurations, coverage of all (Fig. 15) and voxels of each interest class (Fig. 16);
// voxels of each of `classes` (Fig. 14 a–d). Returns what was written, in figure order.
std::vector<FigureRef> WriteComparisonFigures(const std::filesystem::path& dir,
                                              const std::vector<Group>& groups,
                                              const std::vector<std::string>& classes);

// A curve of means against `x`, with the 95 % band (clipped to [0, y_max]) when every point
// has several values.
plot::Series SummarySeries(const std::string& title, const std::vector<double>& x,
                           const std::vector<Summary>& y, double y_max);

// The label of a group in legends and tables: "svoi", "svoi (seed code)", "svoi (bayes)".
std::string GroupLabel(const Group& group);

}  // namespace semexp::report
