#include "pipeline/report/figures.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>

#include "pipeline/plot/plot.h"
#include "pipeline/report/stats.h"

namespace semexp::report {
namespace {

double ClassVoxels(const RunData& run, size_t i, const void* arg) {
  const auto& name = *static_cast<const std::string*>(arg);
  const auto it = run.class_voxels.find(name);
  return it == run.class_voxels.end() ? 0.0 : static_cast<double>(it->second[i]);
}

// A class name as a file-name part.
std::string Slug(const std::string& s) {
  std::string out = s;
  for (char& c : out) {
    if (std::isalnum(static_cast<unsigned char>(c)) == 0 && c != '-') c = '_';
  }
  return out;
}

bool HasInterest(const Group& g) { return !g.runs.front()->interest.empty(); }

plot::Series SeriesOf(const Group& g, const MeanSeries& m, double y_max) {
  plot::Series s;
  s.title = GroupLabel(g);
  s.x = m.x;
  s.y = m.mean;
  if (g.runs.size() > 1) {
    // Counts and percentages are never negative (nor coverage above 100 %): a band past the
    // axis range would only be clipped badly.
    for (size_t i = 0; i < m.x.size(); ++i) {
      s.y_low.push_back(std::max(m.low[i], 0.0));
      s.y_high.push_back(std::min(m.high[i], y_max));
    }
  }
  s.dashed = !g.runs.front()->PaperSetup();
  return s;
}

}  // namespace

double CoveragePercent(const RunData& run, size_t index, const void* /*arg*/) {
  return 100.0 * PaperCoverage(run.iterations[index]);
}

std::string GroupLabel(const Group& group) { return group.label; }

plot::Series SummarySeries(const std::string& title, const std::vector<double>& x,
                           const std::vector<Summary>& y, double y_max) {
  plot::Series s;
  s.title = title;
  s.x = x;
  bool band = !y.empty();
  for (const Summary& m : y) {
    s.y.push_back(m.mean);
    s.y_low.push_back(std::max(0.0, m.mean - m.half_width));
    s.y_high.push_back(std::min(y_max, m.mean + m.half_width));
    band = band && m.n > 1;
  }
  if (!band) {
    s.y_low.clear();
    s.y_high.clear();
  }
  return s;
}

MeanSeries MeanOverRuns(const Group& group,
                        double (*value)(const RunData& run, size_t index, const void* arg),
                        const void* arg) {
  int first = group.runs.front()->iterations.front().iteration;
  int last = first;
  for (const RunData* run : group.runs) {
    first = std::min(first, run->iterations.front().iteration);
    last = std::max(last, run->iterations.back().iteration);
  }
  MeanSeries m;
  for (int it = first; it <= last; ++it) {
    std::vector<double> values;
    for (const RunData* run : group.runs) {
      // The run's last row at or before this iteration (iterations are ascending).
      const auto& rows = run->iterations;
      const auto after = std::upper_bound(rows.begin(), rows.end(), it,
                                          [](int v, const auto& r) { return v < r.iteration; });
      if (after == rows.begin()) continue;
      values.push_back(value(*run, static_cast<size_t>(after - rows.begin() - 1), arg));
    }
    if (values.empty()) continue;
    const Summary s = Summarize(values);
    m.x.push_back(it);
    m.mean.push_back(s.mean);
    m.low.push_back(s.mean - s.half_width);
    m.high.push_back(s.mean + s.half_width);
  }
  return m;
}

namespace {

// Fig. 13 and 15: coverage vs iteration per group (`all`: also the groups with an object of
// interest).
void WriteCoveragePlot(const std::filesystem::path& dir, const std::vector<Group>& groups,
                       const std::string& name, const std::string& title, bool all) {
  plot::Plot p;
  p.name = name;
  p.title = title;
  p.xlabel = "iteration";
  p.ylabel = "volumetric coverage (%)";
  p.ymin = 0;
  p.ymax = 100;
  for (const Group& g : groups) {
    if (all || !HasInterest(g))
      p.series.push_back(SeriesOf(g, MeanOverRuns(g, CoveragePercent, nullptr), 100.0));
  }
  plot::WritePlot(dir, p);
}

// Fig. 14 and 16: occupied voxels of class `cls` vs iteration per group.
void WriteClassPlot(const std::filesystem::path& dir, const std::vector<Group>& groups,
                    const std::string& name, const std::string& cls, bool all) {
  plot::Plot p;
  p.name = name;
  p.title = "Voxels labelled " + cls;
  p.xlabel = "iteration";
  p.ylabel = "occupied voxels of class " + cls;
  p.ymin = 0;
  p.key = "top left";
  for (const Group& g : groups) {
    if (all || !HasInterest(g)) {
      p.series.push_back(SeriesOf(g, MeanOverRuns(g, ClassVoxels, &cls), HUGE_VAL));
    }
  }
  plot::WritePlot(dir, p);
}

// Fig. 15 and 16, for the groups with objects of interest: coverage of every group, and each
// interest class's voxels.
void WriteInterestFigures(const std::filesystem::path& dir, const std::vector<Group>& groups,
                          const std::string& coverage_of, const std::string& band,
                          std::vector<FigureRef>& out) {
  WriteCoveragePlot(dir, groups, "fig15_coverage_interest",
                    "Volumetric coverage (with objects of interest)", true);
  out.push_back({"Fig. 15", "fig15_coverage_interest",
                 "Volumetric coverage of " + coverage_of +
                     " vs iteration, all configurations including those with an object of "
                     "interest." +
                     band});
  std::set<std::string> interest;
  for (const Group& g : groups)
    interest.insert(g.runs.front()->interest.begin(), g.runs.front()->interest.end());
  for (const std::string& cls : interest) {
    const std::string name = "fig16_" + Slug(cls);
    WriteClassPlot(dir, groups, name, cls, true);
    out.push_back({"Fig. 16", name,
                   "Occupied voxels of the object of interest (" + cls +
                       ") vs iteration, all configurations." + band});
  }
}

}  // namespace

std::vector<FigureRef> WriteComparisonFigures(const std::filesystem::path& dir,
                                              const std::vector<Group>& groups,
                                              const std::vector<std::string>& classes) {
  std::vector<FigureRef> out;
  const std::string coverage_of =
      groups.empty() ? "the bounds box" : groups.front().runs.front()->CoverageName();
  const bool several_seeds =
      std::any_of(groups.begin(), groups.end(), [](const Group& g) { return g.runs.size() > 1; });
  const std::string band = several_seeds ? " Bands: 95 % interval over seeds." : "";

  WriteCoveragePlot(dir, groups, "fig13_coverage", "Volumetric coverage", false);
  out.push_back({"Fig. 13", "fig13_coverage",
                 "Volumetric coverage of " + coverage_of +
                     " vs iteration, every configuration without an object of interest." +
                     band});
  const char* panel = "abcdefghijklmnopqrstuvwxyz";
  for (size_t c = 0; c < classes.size(); ++c) {
    const std::string name = "fig14" + std::string(1, panel[c % 26]) + "_" + Slug(classes[c]);
    WriteClassPlot(dir, groups, name, classes[c], false);
    out.push_back({"Fig. 14" + std::string(1, panel[c % 26]), name,
                   "Occupied voxels fused to class " + classes[c] + " vs iteration." + band});
  }
  if (std::any_of(groups.begin(), groups.end(), HasInterest)) {
    WriteInterestFigures(dir, groups, coverage_of, band, out);
  }
  return out;
}

}  // namespace semexp::report
