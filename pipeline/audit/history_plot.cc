#include "pipeline/audit/history_plot.h"

#include <limits>

namespace semexp::audit {
namespace {

constexpr double kHalfWidth = 0.2;    // diamond half-width in updates (< 0.5: x stays ascending)
constexpr double kHalfHeight = 0.03;  // diamond half-height in confidence
constexpr size_t kTitleClasses = 8;   // fused classes named in the title before "..."

}  // namespace

bool IsFlip(const std::vector<Observation>& history, size_t i) {
  if (i == 0) return false;
  const Observation& a = history[i - 1];
  const Observation& b = history[i];
  return a.stage_run_id == b.stage_run_id && a.fused_class && b.fused_class &&
         *a.fused_class != *b.fused_class;
}

plot::Plot HistoryPlot(const std::string& name, const std::string& voxel,
                       const std::vector<Observation>& history,
                       const std::vector<std::string>& fused_names) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  plot::Plot p;
  p.name = name;
  p.xlabel = "update (frames that observed the voxel, in order)";
  p.ylabel = "confidence";
  p.ymin = 0;
  p.ymax = 1.05;
  p.key = "bottom left";

  plot::Series fused{"fused confidence", {}, {}, {}, {}, "#332288", false};
  plot::Series upper{"observed confidence", {}, {}, {}, {}, "#CC6677", false};
  plot::Series lower{"", {}, {}, {}, {}, "#CC6677", false};
  plot::Series flips{"fused class change", {}, {}, {}, {}, "#555555", true};
  std::string sequence;
  size_t named = 0;
  for (size_t i = 0; i < history.size(); ++i) {
    const auto x = static_cast<double>(i + 1);
    const Observation& o = history[i];
    fused.x.push_back(x);
    fused.y.push_back(o.fused_class ? o.fused_confidence : nan);
    if (o.observed_class) {
      for (auto [series, dy] : {std::pair{&upper, kHalfHeight}, {&lower, -kHalfHeight}}) {
        const double y = o.observed_confidence;
        series->x.insert(series->x.end(), {x - kHalfWidth, x, x + kHalfWidth, x + kHalfWidth});
        series->y.insert(series->y.end(), {y, y + dy, y, nan});
      }
    }
    if (IsFlip(history, i)) {
      flips.x.insert(flips.x.end(), {x, x, x});
      flips.y.insert(flips.y.end(), {0.0, 1.0, nan});
    }
    if (i == 0 || IsFlip(history, i)) {
      if (named < kTitleClasses) {
        sequence += (i == 0 ? "" : " > ") + fused_names[i] +
                    (i == 0 ? "" : " (" + std::to_string(i + 1) + ")");
      } else if (named == kTitleClasses) {
        sequence += " > ...";
      }
      ++named;
    }
  }
  p.title = "voxel " + voxel + ": " + sequence;
  p.series.push_back(std::move(fused));
  if (!upper.x.empty()) {
    p.series.push_back(std::move(upper));
    p.series.push_back(std::move(lower));
  }
  if (!flips.x.empty()) p.series.push_back(std::move(flips));
  return p;
}

}  // namespace semexp::audit
