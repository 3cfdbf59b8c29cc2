#pragma once

// Figures of one metric against one parameter, with 95 % intervals over seeds: a sweep (each
// configuration ran with another value of one recorded option, semexp-report --sweep
// STAGE.OPTION) and the detection threshold (re-applied to the final maps' object counts,
// nothing re-explored).

#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/report/figures.h"
#include "pipeline/report/run_data.h"
#include "pipeline/report/stats.h"

namespace semexp::report {

// A sweep's parameter value per configuration (ascending), from the recorded `option`
// ("explore.alpha"). Throws Error naming a run's run.db when it did not record the option or
// recorded something other than a number.
struct SweepPoint {
  double value = 0;
  const Group* group = nullptr;
};
std::vector<SweepPoint> SweepPoints(const std::vector<Group>& groups, const std::string& option);

// fig_sweep_OPTION_coverage, _objects (detected and sufficiently labelled) and _labels (label
// accuracy); none for fewer than two configurations.
std::vector<FigureRef> WriteSweepFigures(const std::filesystem::path& dir,
                                         const std::vector<Group>& groups,
                                         const std::string& option);

// Detected objects of each configuration at detection thresholds 1..kDetectionThresholds
// voxels (Table 4 uses semexp-metrics --min-detected-voxels, 3).
constexpr int kDetectionThresholds = 10;
struct DetectionRow {
  std::string label;
  std::vector<Summary> detected;  // [t - 1]: at threshold t
};
std::vector<DetectionRow> DetectionAtThresholds(const std::vector<Group>& groups);
// detection.csv: configuration,threshold,detected,detected_ci95,seeds.
std::string DetectionCsv(const std::vector<DetectionRow>& rows);
// fig_detection_threshold; nullopt-like empty name when no run has ground-truth objects.
std::vector<FigureRef> WriteDetectionFigure(const std::filesystem::path& dir,
                                            const std::vector<DetectionRow>& rows);

}  // namespace semexp::report
