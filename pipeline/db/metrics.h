#pragma once

// The map metrics in run.db (objects, iteration_metrics, class_metrics, object_metrics): what
// semexp-metrics measured after each iteration; render's plots and the report read them.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/db/database.h"

namespace semexp::db {

// One row of objects: a ground-truth object of the world.
struct ObjectRow {
  int64_t id = 0;  // instance id
  std::string name;
  int class_id = 0;
  std::string class_name;
  int64_t surface_voxels = 0;
  bool operator==(const ObjectRow&) const = default;
};

// One row of iteration_metrics.
struct IterationMetricsRow {
  int iteration = 0;
  double coverage_bounds = 0;
  double coverage_observable = 0;
  int64_t free = 0;
  int64_t occupied_unlabelled = 0;
  int64_t occupied_low_conf = 0;
  int64_t occupied_high_conf = 0;
  int64_t unknown = 0;
  std::optional<double> label_accuracy;  // nullopt without ground truth
  std::optional<double> coverage_box;    // nullopt when the world declares no coverage_box
  std::optional<double> ece;             // nullopt without labelled surface voxels
  bool operator==(const IterationMetricsRow&) const = default;
};

// One row of class_metrics.
struct ClassMetricsRow {
  int iteration = 0;
  int class_id = 0;
  int64_t occupied_voxels = 0;
  std::optional<double> iou;  // nullopt without ground truth
  bool operator==(const ClassMetricsRow&) const = default;
};

// One row of object_metrics.
struct ObjectMetricsRow {
  int iteration = 0;
  int64_t object_id = 0;
  int64_t surface_voxels = 0;
  int64_t occupied_with_class = 0;
  bool detected = false;
  bool sufficiently_labelled = false;
  bool operator==(const ObjectMetricsRow&) const = default;
};

// One row of calibration_bins (the final map's).
struct CalibrationBinRow {
  int bin = 0;
  int64_t voxels = 0;
  double confidence_sum = 0;
  int64_t correct = 0;
  bool operator==(const CalibrationBinRow&) const = default;
};

// One row of sufficiency_grid (the final map's).
struct SufficiencyRow {
  double confidence_threshold = 0;
  int visits_threshold = 0;
  int64_t sufficiently_labelled = 0;
  bool operator==(const SufficiencyRow&) const = default;
};

// The tables of one metrics run.
struct MetricsTables {
  std::vector<ObjectRow> objects;
  std::vector<IterationMetricsRow> iterations;
  std::vector<ClassMetricsRow> classes;       // of iterations listed in `iterations`
  std::vector<ObjectMetricsRow> object_rows;  // of those iterations and of `objects`
  std::vector<CalibrationBinRow> calibration;  // by bin
  std::vector<SufficiencyRow> sufficiency;     // by confidence, then visits threshold
  bool operator==(const MetricsTables&) const = default;
};

// Replaces all the tables by `tables`, attributed to `stage_run_id`, in one transaction: a
// failure leaves the previous metrics as they were. Inserts the objects, then per iteration (in
// the order given) its iteration_metrics row, its class_metrics rows and its object_metrics
// rows (each in the order given).
void ReplaceMetrics(Database& db, int64_t stage_run_id, const MetricsTables& tables);

// All the tables: objects by id, iterations ascending, class and object rows by iteration, then
// class / object id; calibration by bin, sufficiency by thresholds.
MetricsTables ReadMetrics(Database& db);

// The final map's calibration bins, by bin; its sufficiency grid by thresholds.
std::vector<CalibrationBinRow> ReadCalibration(Database& db);
std::vector<SufficiencyRow> ReadSufficiency(Database& db);

// Every iteration_metrics row, ascending.
std::vector<IterationMetricsRow> ReadIterationMetrics(Database& db);

// Which class_metrics rows ReadClassMetrics returns.
enum class ClassRows {
  kAll,
  kEverOccupied,  // only classes with occupied voxels at some iteration
};

// class_metrics rows by class id, then iteration.
std::vector<ClassMetricsRow> ReadClassMetrics(Database& db, ClassRows which = ClassRows::kAll);

// An object's metrics at one iteration with the object's name and class.
struct NamedObjectMetrics {
  std::string name;
  std::string class_name;
  ObjectMetricsRow metrics;
};

// The object_metrics rows of `iteration` joined with their objects, by object id.
std::vector<NamedObjectMetrics> ReadObjectMetricsAt(Database& db, int iteration);

// The options JSON of the stage run that wrote the first iteration_metrics row, or nullopt when
// there is none.
std::optional<std::string> MetricsRunOptionsJson(Database& db);

}  // namespace semexp::db
