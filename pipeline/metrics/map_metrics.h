#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <vector>

#include "pipeline/map/semantic_octree.h"
#include "pipeline/metrics/ground_truth.h"
#include "pipeline/metrics/voxel_counts.h"

namespace semexp::metrics {

// Thresholds of the per-object counts (schemas/options.md).
struct Thresholds {
  double confidence = 0.7;      // a voxel is confidently labelled at or above this
  int visits = 3;               // ... or when observed in at least this many frames
  int min_detected_voxels = 3;  // an object is detected with this many voxels of its class
};

// The detection rule: an object with `with_class` occupied surface voxels of its class is
// detected at `min_detected_voxels` (the report re-applies it at other thresholds).
bool Detected(uint64_t with_class, int min_detected_voxels);

// One object's counts in one map state.
struct ObjectMetrics {
  uint64_t surface_voxels = 0;         // its surface voxels (GroundTruth)
  uint64_t occupied_with_class = 0;    // of those, occupied and fused to its class
  uint64_t confident = 0;              // of those, confidence >= threshold or visits >= threshold
  bool detected = false;               // occupied_with_class >= min_detected_voxels
  bool sufficiently_labelled = false;  // detected and 2 * confident >= occupied_with_class
};

// One class's counts in one map state.
struct ClassMetrics {
  uint64_t occupied_voxels = 0;  // occupied grid voxels fused to the class
  uint64_t intersection = 0;     // ... that are surface voxels of an object of the class
  uint64_t truth_voxels = 0;     // surface voxels of the class's objects (0 without truth)
  // |occupied ∩ truth| / |occupied ∪ truth|; nullopt without ground truth or an empty union.
  std::optional<double> iou;
};

// Calibration of fused confidences: the labelled occupied voxels on some object's surface (the
// voxels label accuracy counts) by fused confidence, in bins [b / 10, (b + 1) / 10) (1 in the
// last): how many, the sum of their confidences, how many carry one of those objects' classes.
inline constexpr int kCalibrationBins = 10;
struct CalibrationBin {
  uint64_t voxels = 0;
  double confidence_sum = 0;
  uint64_t correct = 0;
  bool operator==(const CalibrationBin&) const = default;
};
using Calibration = std::array<CalibrationBin, kCalibrationBins>;

// The expected calibration error: sum over bins of |correct - confidence_sum| over all voxels
// (= sum_b n_b / N |accuracy_b - mean confidence_b|); nullopt without any voxel.
std::optional<double> ExpectedCalibrationError(const Calibration& bins);

// Metrics of one map state over a grid (schemas/options.md).
struct MapMetrics {
  VoxelCounts counts;              // grid voxels by state
  double coverage_observable = 0;  // known / all over the observable voxels
  // Labelled occupied voxels on some object's surface whose class is one of those objects'
  // classes, over all labelled occupied voxels on some surface; nullopt without any.
  std::optional<double> label_accuracy;
  Calibration calibration{};         // over the same voxels as label_accuracy
  std::optional<double> ece;         // ExpectedCalibrationError(calibration)
  std::map<int, ClassMetrics> classes;  // by class id: map classes and ground-truth classes
  std::vector<ObjectMetrics> objects;   // per World::objects entry (empty without a world)
};

// Measures `tree` on `gt`'s grid. `world` (the one `gt` was built from) may be null: then the
// grid's voxels are all observable and the object, accuracy and IoU parts stay empty.
MapMetrics Measure(const map::SemanticOcTree& tree, const GroundTruth& gt,
                   const world::World* world, const Thresholds& thresholds);

// "Sufficiently labelled" under other thresholds, on one map state: for each confidence and
// visits threshold, how many objects are detected and have half of their class's voxels at or
// above either (Thresholds' rule). Only the metric changes, not the map: no re-exploration.
struct SufficiencyCell {
  double confidence = 0;
  int visits = 0;
  uint64_t sufficiently_labelled = 0;
  bool operator==(const SufficiencyCell&) const = default;
};
std::vector<SufficiencyCell> SufficiencyGrid(const map::SemanticOcTree& tree, const GroundTruth& gt,
                                             const world::World& world,
                                             std::span<const double> confidences,
                                             std::span<const int> visits,
                                             int min_detected_voxels);

// The thresholds semexp-metrics' sufficiency grid covers (schemas/options.md), which the report
// plots; Table 4's defaults (0.7, 3) are among them.
inline constexpr std::array<double, 5> kSufficiencyConfidences = {0.5, 0.6, 0.7, 0.8, 0.9};
inline constexpr std::array<int, 5> kSufficiencyVisits = {1, 2, 3, 4, 5};

}  // namespace semexp::metrics
