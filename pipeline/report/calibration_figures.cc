#include "pipeline/report/calibration_figures.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <string>

#include "pipeline/metrics/map_metrics.h"
#include "pipeline/plot/plot.h"
#include "pipeline/report/stats.h"
#include "pipeline/report/table4.h"

namespace semexp::report {
namespace {

// Calibration bins summed over every run of each fusion mode.
std::map<std::string, metrics::Calibration> PoolByFusion(const std::vector<Group>& groups) {
  std::map<std::string, metrics::Calibration> pooled;
  for (const Group& g : groups) {
    for (const RunData* r : g.runs) {
      for (const db::CalibrationBinRow& b : r->calibration) {
        if (b.bin < 0 || b.bin >= metrics::kCalibrationBins) continue;
        metrics::CalibrationBin& p =
            pooled[r->fusion.empty() ? "max" : r->fusion][static_cast<size_t>(b.bin)];
        p.voxels += static_cast<uint64_t>(b.voxels);
        p.confidence_sum += b.confidence_sum;
        p.correct += static_cast<uint64_t>(b.correct);
      }
    }
  }
  return pooled;
}

std::optional<FigureRef> ReliabilityDiagram(const std::filesystem::path& dir,
                                            const std::vector<Group>& groups) {
  const auto pooled = PoolByFusion(groups);
  if (pooled.empty()) return std::nullopt;
  plot::Plot p;
  p.name = "fig_reliability";
  p.title = "Reliability of fused confidences";
  p.xlabel = "mean fused confidence in the bin";
  p.ylabel = "fraction of the bin's voxels with the true class";
  p.ymin = 0;
  p.ymax = 1;
  p.key = "top left";
  std::string caption =
      "Reliability diagram of the final maps: the labelled occupied voxels on an object's surface "
      "in ten confidence bins, pooled over every run of each fusion mode; on the diagonal a "
      "confidence is the chance that the label is right. ECE:";
  for (const auto& [fusion, bins] : pooled) {
    plot::Series s;
    s.title = fusion + " fusion";
    for (const metrics::CalibrationBin& b : bins) {
      if (b.voxels == 0) continue;
      s.x.push_back(b.confidence_sum / static_cast<double>(b.voxels));
      s.y.push_back(static_cast<double>(b.correct) / static_cast<double>(b.voxels));
    }
    const double ece = metrics::ExpectedCalibrationError(bins).value_or(0);
    caption += " " + fusion + " " + FormatFixed(ece, 3) + ";";
    p.series.push_back(std::move(s));
  }
  plot::Series diagonal;
  diagonal.title = "perfect calibration";
  diagonal.x = {0, 1};
  diagonal.y = {0, 1};
  diagonal.color = "#888888";
  diagonal.dashed = true;
  p.series.push_back(diagonal);
  plot::WritePlot(dir, p);
  caption.back() = '.';
  return FigureRef{"Calibration", p.name, caption};
}

// Sufficiently labelled objects of `r` at the thresholds, or nullopt when not recorded.
std::optional<double> SufficientAt(const RunData& r, double confidence, int visits) {
  for (const db::SufficiencyRow& row : r.sufficiency) {
    if (std::abs(row.confidence_threshold - confidence) < 1e-9 && row.visits_threshold == visits) {
      return static_cast<double>(row.sufficiently_labelled);
    }
  }
  return std::nullopt;
}

// One curve per configuration: sufficiently labelled against one threshold, the other fixed.
plot::Plot SufficiencyPlot(const std::vector<Group>& groups, bool over_confidence) {
  plot::Plot p;
  p.name = over_confidence ? "fig_sufficiency_confidence" : "fig_sufficiency_visits";
  p.title = over_confidence ? "Sufficiently labelled vs confidence threshold (visits >= 3)"
                            : "Sufficiently labelled vs visits threshold (confidence >= 0.7)";
  p.xlabel = over_confidence ? "confidence threshold" : "visits threshold";
  p.ylabel = "sufficiently labelled objects";
  p.ymin = 0;
  p.key = over_confidence ? "bottom left" : "bottom right";
  const auto& confidences = metrics::kSufficiencyConfidences;
  const auto& visits = metrics::kSufficiencyVisits;
  const size_t n = over_confidence ? confidences.size() : visits.size();
  for (const Group& g : groups) {
    std::vector<double> x;
    std::vector<Summary> y;
    for (size_t i = 0; i < n; ++i) {
      std::vector<double> values;
      for (const RunData* r : g.runs) {
        const std::optional<double> v = over_confidence ? SufficientAt(*r, confidences[i], 3)
                                                        : SufficientAt(*r, 0.7, visits[i]);
        if (v) values.push_back(*v);
      }
      if (values.size() != g.runs.size()) {
        x.clear();  // a run without the grid: no curve for this configuration
        break;
      }
      x.push_back(over_confidence ? confidences[i] : static_cast<double>(visits[i]));
      y.push_back(Summarize(values));
    }
    if (x.empty()) continue;
    plot::Series s =
        SummarySeries(GroupLabel(g), x, y, std::numeric_limits<double>::infinity());
    s.dashed = !g.runs.front()->PaperSetup();
    p.series.push_back(std::move(s));
  }
  return p;
}

}  // namespace

std::vector<FigureRef> WriteCalibrationFigures(const std::filesystem::path& dir,
                                               const std::vector<Group>& groups) {
  std::vector<FigureRef> out;
  if (const std::optional<FigureRef> reliability = ReliabilityDiagram(dir, groups)) {
    out.push_back(*reliability);
  }
  bool several_seeds = false;
  for (const Group& g : groups) several_seeds = several_seeds || g.runs.size() > 1;
  const std::string band = several_seeds ? " Bands: 95 % interval over seeds." : "";
  for (const bool over_confidence : {true, false}) {
    const plot::Plot p = SufficiencyPlot(groups, over_confidence);
    if (p.series.empty()) continue;
    plot::WritePlot(dir, p);
    out.push_back(
        {"Sensitivity", p.name,
         std::string("Objects sufficiently labelled on the final maps as the ") +
             (over_confidence ? "confidence threshold varies (visits threshold 3)"
                              : "visits threshold varies (confidence threshold 0.7)") +
             ": the same maps measured again, nothing re-explored; Table 4 uses 0.7 and 3." +
             band});
  }
  return out;
}

}  // namespace semexp::report
