#include "pipeline/metrics/map_metrics.h"

#include <cmath>

namespace semexp::metrics {
namespace {

double Fraction(uint64_t num, uint64_t den) {
  return den == 0 ? 0.0 : static_cast<double>(num) / static_cast<double>(den);
}

int CalibrationBinOf(float confidence) {
  const int b = static_cast<int>(static_cast<double>(confidence) * kCalibrationBins);
  return b < 0 ? 0 : (b >= kCalibrationBins ? kCalibrationBins - 1 : b);
}

// The node of grid voxel `i`, or null where the map knows nothing.
const map::SemanticOcTreeNode* NodeAt(const map::SemanticOcTree& tree, const VoxelGrid& grid,
                                      uint64_t i) {
  octomap::OcTreeKey key;
  for (int a = 0; a < 3; ++a) {
    key[static_cast<unsigned>(a)] = static_cast<octomap::key_type>(grid.Key(i, a));
  }
  return tree.search(key);
}

// Thresholds' rules, one place for Measure and SufficiencyGrid: a voxel is confident at or above
// either threshold (compared in float, the node's precision: a stored 0.7F is >= 0.7); an object
// is sufficiently labelled when detected and at least half of its class's voxels are confident.
bool Confident(float confidence, int visits, double confidence_threshold, int visits_threshold) {
  return confidence >= static_cast<float>(confidence_threshold) || visits >= visits_threshold;
}
bool Sufficient(uint64_t with_class, uint64_t confident, int min_detected_voxels) {
  return Detected(with_class, min_detected_voxels) && 2 * confident >= with_class;
}

}  // namespace

bool Detected(uint64_t with_class, int min_detected_voxels) {
  return with_class >= static_cast<uint64_t>(min_detected_voxels);
}

std::optional<double> ExpectedCalibrationError(const Calibration& bins) {
  uint64_t voxels = 0;
  double gap = 0;
  for (const CalibrationBin& b : bins) {
    voxels += b.voxels;
    gap += std::abs(static_cast<double>(b.correct) - b.confidence_sum);
  }
  if (voxels == 0) return std::nullopt;
  return gap / static_cast<double>(voxels);
}

namespace {

// Measure's counts over surface voxels, for the label accuracy.
struct SurfaceTally {
  uint64_t labelled = 0;
  uint64_t correct = 0;
};

// Each truth class of the objects on a voxel once (a voxel on two chairs is one chair voxel),
// counted as that class's truth voxel.
std::vector<int> TruthClasses(const std::vector<uint32_t>& surface, const world::World* world,
                              MapMetrics& m) {
  std::vector<int> truth_classes;
  for (uint32_t o : surface) {
    const int c = world->objects[o].class_id;
    bool seen = false;
    for (int t : truth_classes) seen = seen || t == c;
    if (!seen) {
      truth_classes.push_back(c);
      ++m.classes[c].truth_voxels;
    }
  }
  return truth_classes;
}

// An occupied voxel whose node has a class: confidence counts, its class's intersection, the
// calibration bins and accuracy when it lies on a surface, and the objects of its class there.
void AddLabelledVoxel(const map::SemanticOcTreeNode& node, const std::vector<uint32_t>& surface,
                      const std::vector<int>& truth_classes, const world::World* world,
                      const Thresholds& thresholds, MapMetrics& m, SurfaceTally& tally) {
  // Compared in float, the node's precision: a stored 0.7F is >= 0.7.
  const bool confident_conf = node.confidence >= static_cast<float>(thresholds.confidence);
  ++(confident_conf ? m.counts.occupied_high_confidence : m.counts.occupied_low_confidence);
  const int cls = static_cast<int>(node.label) - 1;
  ClassMetrics& cm = m.classes[cls];
  ++cm.occupied_voxels;
  bool correct = false;
  for (int t : truth_classes) correct = correct || t == cls;
  if (correct) ++cm.intersection;
  if (!surface.empty()) {
    ++tally.labelled;
    tally.correct += correct ? 1 : 0;
    CalibrationBin& bin = m.calibration[static_cast<size_t>(CalibrationBinOf(node.confidence))];
    ++bin.voxels;
    bin.confidence_sum += static_cast<double>(node.confidence);
    bin.correct += correct ? 1 : 0;
  }
  const bool confident = Confident(node.confidence, static_cast<int>(node.visits),
                                   thresholds.confidence, thresholds.visits);
  for (uint32_t o : surface) {
    if (world->objects[o].class_id != cls) continue;
    ++m.objects[o].occupied_with_class;
    m.objects[o].confident += confident ? 1 : 0;
  }
}

// The ratios from the counts: label accuracy and ECE (with truth), IoU per class, and each
// object's detection and sufficiency.
void FinishMetrics(bool has_truth, const SurfaceTally& tally, const Thresholds& thresholds,
                   MapMetrics& m) {
  if (has_truth && tally.labelled > 0) {
    m.label_accuracy = Fraction(tally.correct, tally.labelled);
    m.ece = ExpectedCalibrationError(m.calibration);
  }
  for (auto& [cls, cm] : m.classes) {
    const uint64_t uni = cm.occupied_voxels + cm.truth_voxels - cm.intersection;
    if (has_truth && uni > 0) cm.iou = Fraction(cm.intersection, uni);
  }
  for (ObjectMetrics& om : m.objects) {
    om.detected = Detected(om.occupied_with_class, thresholds.min_detected_voxels);
    om.sufficiently_labelled =
        Sufficient(om.occupied_with_class, om.confident, thresholds.min_detected_voxels);
  }
}

}  // namespace

MapMetrics Measure(const map::SemanticOcTree& tree, const GroundTruth& gt,
                   const world::World* world, const Thresholds& thresholds) {
  MapMetrics m;
  const VoxelGrid& grid = gt.grid;
  const bool has_truth = world != nullptr;
  const size_t num_objects = has_truth ? world->objects.size() : 0;
  m.objects.resize(num_objects);
  for (size_t o = 0; o < num_objects; ++o) {
    m.objects[o].surface_voxels = gt.object_surface_voxels[o];
  }
  uint64_t known_observable = 0;
  SurfaceTally tally;
  const uint64_t n = grid.size();
  for (uint64_t i = 0; i < n; ++i) {
    const std::vector<uint32_t> surface =
        has_truth ? gt.SurfaceObjects(i) : std::vector<uint32_t>{};
    const std::vector<int> truth_classes = TruthClasses(surface, world, m);
    const bool observable = gt.observable.empty() || gt.observable[i] != 0;
    const map::SemanticOcTreeNode* node = NodeAt(tree, grid, i);
    if (node == nullptr) {
      ++m.counts.unknown;
      continue;
    }
    if (observable) ++known_observable;
    if (!tree.isNodeOccupied(node)) {
      ++m.counts.free;
    } else if (node->label == 0) {
      ++m.counts.occupied_unlabelled;
    } else {
      AddLabelledVoxel(*node, surface, truth_classes, world, thresholds, m, tally);
    }
  }
  const uint64_t observable_total = gt.observable.empty() ? n : gt.observable_count;
  m.coverage_observable = Fraction(known_observable, observable_total);
  FinishMetrics(has_truth, tally, thresholds, m);
  return m;
}

std::vector<SufficiencyCell> SufficiencyGrid(const map::SemanticOcTree& tree, const GroundTruth& gt,
                                             const world::World& world,
                                             std::span<const double> confidences,
                                             std::span<const int> visits,
                                             int min_detected_voxels) {
  // Per object, the (confidence, visits) of its surface voxels occupied with its class.
  std::vector<std::vector<std::pair<float, int>>> with_class(world.objects.size());
  for (uint64_t i = 0; i < gt.grid.size(); ++i) {
    const std::vector<uint32_t> surface = gt.SurfaceObjects(i);
    if (surface.empty()) continue;
    const map::SemanticOcTreeNode* node = NodeAt(tree, gt.grid, i);
    if (node == nullptr || !tree.isNodeOccupied(node) || node->label == 0) continue;
    const int cls = static_cast<int>(node->label) - 1;
    for (uint32_t o : surface) {
      if (world.objects[o].class_id == cls) {
        with_class[o].emplace_back(node->confidence, static_cast<int>(node->visits));
      }
    }
  }
  std::vector<SufficiencyCell> cells;
  for (double c : confidences) {
    for (int v : visits) {
      SufficiencyCell cell{c, v, 0};
      for (const auto& voxels : with_class) {
        uint64_t confident = 0;
        for (const auto& [conf, n] : voxels) confident += Confident(conf, n, c, v) ? 1 : 0;
        cell.sufficiently_labelled += Sufficient(voxels.size(), confident, min_detected_voxels);
      }
      cells.push_back(cell);
    }
  }
  return cells;
}

}  // namespace semexp::metrics
