#pragma once

// The report's figures of the final maps' fused confidences and of the "sufficiently labelled"
// thresholds, from what semexp-metrics recorded (no re-exploration, no re-fusion).

#include <filesystem>
#include <vector>

#include "pipeline/report/figures.h"
#include "pipeline/report/run_data.h"

namespace semexp::report {

// Writes into `dir` (nothing when no run has ground truth):
//   fig_reliability: accuracy against mean fused confidence per confidence bin, the bins pooled
//     over every run of each fusion mode, beside the diagonal of perfect calibration;
//   fig_sufficiency_confidence, fig_sufficiency_visits: sufficiently labelled objects against the
//     confidence threshold (visits threshold 3) and the visits threshold (confidence 0.7), one
//     curve per configuration, bands 95 % over seeds.
// Returns what was written, in that order.
std::vector<FigureRef> WriteCalibrationFigures(const std::filesystem::path& dir,
                                               const std::vector<Group>& groups);

}  // namespace semexp::report
