#pragma once

#include <string>

#include "pipeline/metrics/map_metrics.h"

namespace semexp::app {
struct StageContext;
}

namespace semexp::stages {

// Options of semexp-metrics (defaults: schemas/options.md).
struct MetricsOptions {
  std::string world;      // ground-truth world; empty = RUN/world.json (none: no ground truth)
  metrics::Thresholds thresholds;  // confidence, visits and detection thresholds

  // Throws UsageError naming the option.
  void Check() const;
};

// Re-fuses RUN/clouds (with the options of the run's last semexp-fuse, frame order of RUN/flight) and measures the map
// after every iteration against the world: run.db objects, iteration_metrics, class_metrics,
// object_metrics (replaced in one transaction) and RUN/metrics/{iterations,classes,objects}.csv.
void RunMetrics(const MetricsOptions& options, app::StageContext& ctx);

}  // namespace semexp::stages
