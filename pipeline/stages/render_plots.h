#pragma once

// Per-run metric plots of semexp-render (schemas/figures.md): coverage, voxel types and classes
// over the iterations, from run.db's iteration_metrics and class_metrics, through gnuplot.

#include <map>
#include <string>
#include <vector>

#include "pipeline/core/fs.h"
#include "pipeline/core/labels.h"
#include "pipeline/db/database.h"
#include "pipeline/plot/plot.h"

namespace semexp::stages {

// run.db's metrics of one run, one entry per iteration in iteration order.
struct RunMetrics {
  std::vector<double> iteration;
  std::vector<double> coverage_bounds;  // fractions, as stored
  std::vector<double> coverage_observable;
  std::vector<double> free;
  std::vector<double> occupied_unlabelled;
  std::vector<double> occupied_low_conf;
  std::vector<double> occupied_high_conf;
  std::vector<double> unknown;
  // Occupied voxels per class id (NaN where the class has no row), for classes with any voxel.
  std::map<int, std::vector<double>> class_voxels;
  // semexp-metrics' --confidence-threshold as it recorded it (the low/high split).
  std::string confidence_threshold = "0.7";
};

// Reads the metrics semexp-metrics wrote; throws Error(db_path, "iteration_metrics",
// "empty (run semexp-metrics first)") when there are none.
RunMetrics ReadRunMetrics(db::Database& database, const fs::path& db_path);

// Series colours for classes wanting `wanted` (their label set colours), in order: a class keeps
// its own colour when it shows on white and differs from the colours chosen before it, else it
// takes the next palette colour that does.
std::vector<std::string> ClassColors(const std::vector<Rgb>& wanted);

// The three plots: coverage (%), voxel_types and classes; `run_name` heads their titles.
std::vector<plot::Plot> RunPlots(const RunMetrics& metrics, const LabelSet& labels,
                                 const std::string& run_name);

}  // namespace semexp::stages
