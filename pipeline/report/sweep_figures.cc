#include "pipeline/report/sweep_figures.h"

#include <algorithm>
#include <limits>
#include <optional>

#include "pipeline/core/error.h"
#include "pipeline/metrics/map_metrics.h"
#include "pipeline/plot/plot.h"
#include "pipeline/report/table4.h"
#include "pipeline/report/variants.h"

namespace semexp::report {
namespace {

// The group's recorded `option` as a number (its runs agree: GroupSettings).
double RecordedNumber(const Group& g, const std::string& option) {
  const Settings settings = GroupSettings(g);
  const auto it = settings.find(option);
  const std::string db_file = (g.runs.front()->dir / "run.db").string();
  Require(it != settings.end(), db_file, option,
          "not recorded (--sweep takes STAGE.OPTION of explore or metrics, e.g. explore.alpha)");
  size_t used = 0;
  double value = 0;
  try {
    value = std::stod(it->second, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  Require(used == it->second.size() && used > 0, db_file, option,
          "recorded '" + it->second + "', not a number");
  return value;
}

// One of kVariantMetrics of each point's runs, mean and band (clipped to [0, `max`]), against
// the parameter.
plot::Series SweepSeries(const std::vector<SweepPoint>& points, const std::string& title,
                         const std::string& metric, double max) {
  std::vector<double> x;
  std::vector<Summary> y;
  for (const SweepPoint& p : points) {
    std::vector<double> values;
    for (const RunData* r : p.group->runs) {
      if (const std::optional<double> v = MetricOf(*r, metric)) values.push_back(*v);
    }
    if (values.empty()) continue;
    x.push_back(p.value);
    y.push_back(Summarize(values));
  }
  return SummarySeries(title, x, y, max);
}

// "alpha" of "explore.alpha", as a file-name part.
std::string OptionStem(const std::string& option) {
  std::string stem = option.substr(option.find('.') + 1);
  std::replace(stem.begin(), stem.end(), '-', '_');
  return stem;
}

}  // namespace

std::vector<SweepPoint> SweepPoints(const std::vector<Group>& groups, const std::string& option) {
  std::vector<SweepPoint> points;
  for (const Group& g : groups) points.push_back({RecordedNumber(g, option), &g});
  std::stable_sort(points.begin(), points.end(),
                   [](const SweepPoint& a, const SweepPoint& b) { return a.value < b.value; });
  return points;
}

std::vector<FigureRef> WriteSweepFigures(const std::filesystem::path& dir,
                                         const std::vector<Group>& groups,
                                         const std::string& option) {
  const std::vector<SweepPoint> points = SweepPoints(groups, option);
  if (points.size() < 2) return {};
  const std::string stem = OptionStem(option);
  const std::string label = option.substr(option.find('.') + 1);
  const std::string band =
      " One point per configuration, the mean over its seeds with a 95 % interval (band).";
  auto make = [&](const std::string& what, const std::string& ylabel) {
    plot::Plot p;
    p.name = "fig_sweep_" + stem + "_" + what;
    p.xlabel = label + " (" + option + ")";
    p.ylabel = ylabel;
    p.ymin = 0;
    return p;
  };
  std::vector<FigureRef> out;
  plot::Plot coverage = make("coverage", "final coverage (%)");
  coverage.title = "Coverage vs " + label;
  coverage.series.push_back(SweepSeries(points, "coverage", "coverage_percent", 100));
  plot::Plot objects = make("objects", "objects");
  objects.title = "Detected and sufficiently labelled objects vs " + label;
  const size_t world_objects = points.front().group->runs.front()->objects.size();
  const double objects_of = world_objects > 0 ? static_cast<double>(world_objects)
                                              : std::numeric_limits<double>::infinity();
  objects.series.push_back(SweepSeries(points, "detected", "detected_objects", objects_of));
  objects.series.push_back(
      SweepSeries(points, "sufficiently labelled", "sufficiently_labelled", objects_of));
  plot::Plot labels = make("labels", "label accuracy (%)");
  labels.title = "Label accuracy vs " + label;
  labels.series.push_back(SweepSeries(points, "label accuracy", "label_accuracy_percent", 100));
  for (plot::Plot* p : {&coverage, &objects, &labels}) {
    if (p->series.front().x.empty()) continue;
    plot::WritePlot(dir, *p);
    out.push_back({"Sweep", p->name, p->title + ": the runs' recorded " + option + "." + band});
  }
  return out;
}

std::vector<DetectionRow> DetectionAtThresholds(const std::vector<Group>& groups) {
  std::vector<DetectionRow> rows;
  for (const Group& g : groups) {
    if (g.runs.front()->objects.empty()) continue;
    DetectionRow row;
    row.label = g.label;
    for (int t = 1; t <= kDetectionThresholds; ++t) {
      std::vector<double> detected;
      for (const RunData* r : g.runs) {
        int n = 0;
        for (const ObjectRow& o : r->objects) {
          n += metrics::Detected(static_cast<uint64_t>(o.occupied_with_class), t) ? 1 : 0;
        }
        detected.push_back(n);
      }
      row.detected.push_back(Summarize(detected));
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

std::string DetectionCsv(const std::vector<DetectionRow>& rows) {
  std::string out = "configuration,threshold,detected,detected_ci95,seeds\n";
  for (const DetectionRow& row : rows) {
    for (size_t t = 0; t < row.detected.size(); ++t) {
      const Summary& s = row.detected[t];
      out += CsvField(row.label) + "," + std::to_string(t + 1) + "," + FormatFixed(s.mean, 2) +
             "," + (s.n > 1 ? FormatFixed(s.half_width, 2) : "") + "," + std::to_string(s.n) +
             "\n";
    }
  }
  return out;
}

std::vector<FigureRef> WriteDetectionFigure(const std::filesystem::path& dir,
                                            const std::vector<DetectionRow>& rows) {
  if (rows.empty()) return {};
  plot::Plot p;
  p.name = "fig_detection_threshold";
  p.title = "Detected objects vs the detection threshold";
  p.xlabel = "least occupied voxels of the object's class";
  p.ylabel = "detected objects";
  p.ymin = 0;
  p.key = "bottom left";
  bool several = false;
  std::vector<double> x;
  for (int t = 1; t <= kDetectionThresholds; ++t) x.push_back(t);
  for (const DetectionRow& row : rows) {
    p.series.push_back(
        SummarySeries(row.label, x, row.detected, std::numeric_limits<double>::infinity()));
    several = several || !p.series.back().y_low.empty();
  }
  plot::WritePlot(dir, p);
  return {{"Sensitivity", p.name,
           "Objects detected on the final maps as the detection threshold varies: the same maps' "
           "object counts measured again, nothing re-explored; Table 4 uses 3 voxels." +
               std::string(several ? " Bands: 95 % interval over seeds." : "")}};
}

}  // namespace semexp::report
