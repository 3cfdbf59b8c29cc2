#include "pipeline/map/integrator.h"

#include <algorithm>
#include <cmath>

#include "pipeline/core/error.h"
#include "pipeline/map/fusion.h"
#include "pipeline/map/ray.h"

namespace semexp::map {
namespace {

constexpr uint8_t kFree = 1;
constexpr uint8_t kOccupied = 2;

}  // namespace

void ApplyFusionAndCompat(const std::string& fusion, const std::string& compat,
                          IntegratorOptions& options) {
  if (fusion == "max") {
    options.fusion = Fusion::kMax;
  } else if (fusion == "bayes") {
    options.fusion = Fusion::kBayes;
  } else {
    throw UsageError("--fusion", "expected max or bayes, got '" + fusion + "'");
  }
  if (compat == "seed-code") {
    // The authors' octomap generator: free space carved to 3 m, points beyond range dropped.
    options.carve_range = std::min(3.0, options.max_range);
    options.carve_far_points = false;
  } else if (compat != "none") {
    throw UsageError("--compat", "expected none or seed-code, got '" + compat + "'");
  }
}

void IntegratorOptions::Check() const {
  if (!(resolution > 0.001 && resolution < 10))
    throw UsageError("--resolution", "expected 0.001..10 m");
  if (!(prob_hit > 0.5 && prob_hit < 1)) throw UsageError("--prob-hit", "expected 0.5 < p < 1");
  if (!(prob_miss > 0 && prob_miss < 0.5)) throw UsageError("--prob-miss", "expected 0 < p < 0.5");
  if (!(clamp_min > 0 && clamp_min < clamp_max && clamp_max < 1)) {
    throw UsageError("--clamp-min", "expected 0 < clamp-min < clamp-max < 1");
  }
  if (!(occupancy_threshold > 0 && occupancy_threshold < 1)) {
    throw UsageError("--occupancy-threshold", "expected 0 < p < 1");
  }
  if (!(max_range > 0 && max_range < 100)) throw UsageError("--max-range", "expected 0 < m < 100");
  if (!(carve_range > 0 && carve_range <= max_range)) {
    throw UsageError("--carve-range", "expected 0 < carve-range <= max-range");
  }
  if (max_range / resolution > 400) {
    throw UsageError("--max-range", "max-range / resolution must be <= 400 (the per-frame grid)");
  }
  if (!(max_penalty > 0 && max_penalty <= 1))
    throw UsageError("--max-penalty", "expected 0 < f <= 1");
  if (num_classes < TopK::kSize || num_classes > 255) {
    throw UsageError("label_set", "needs 3..255 classes");
  }
  if (!(bayes_floor > 0 && bayes_floor < 0.1F))
    throw UsageError("--bayes-floor", "expected 0 < f < 0.1");
}

Integrator::Integrator(SemanticOcTree& tree, const IntegratorOptions& options)
    : tree_(tree), options_(options) {
  tree_.setProbHit(options.prob_hit);
  tree_.setProbMiss(options.prob_miss);
  tree_.setClampingThresMin(options.clamp_min);
  tree_.setClampingThresMax(options.clamp_max);
  tree_.setOccupancyThres(options.occupancy_threshold);
  // Every key a frame touches lies within max_range of the sensor, plus a voxel of rounding.
  half_ = static_cast<int>(std::ceil(options.max_range / options.resolution)) + 2;
  side_ = 2 * half_ + 1;
  const size_t cells = static_cast<size_t>(side_) * side_ * side_;
  state_.assign(cells, 0);
  slot_.assign(cells, -1);
}

void Integrator::ResetGrid(const octomap::OcTreeKey& centre) {
  std::fill(state_.begin(), state_.end(), 0);
  for (int64_t cell : touched_) slot_[static_cast<size_t>(cell)] = -1;
  touched_.clear();
  for (auto& acc : accumulators_) {
    acc.points = 0;
    acc.sums.clear();
  }
  for (unsigned i = 0; i < 3; ++i) {
    base_[i] = static_cast<octomap::key_type>(std::max(0, static_cast<int>(centre[i]) - half_));
  }
}

int64_t Integrator::Index(const octomap::OcTreeKey& key) const {
  const int x = static_cast<int>(key[0]) - base_[0];
  const int y = static_cast<int>(key[1]) - base_[1];
  const int z = static_cast<int>(key[2]) - base_[2];
  if (x < 0 || y < 0 || z < 0 || x >= side_ || y >= side_ || z >= side_) return -1;
  return (static_cast<int64_t>(x) * side_ + y) * side_ + z;
}

void Integrator::Observe(int64_t cell, const cloud::AnnotatedPoint& p, bool has_topk) {
  if (p.label == 0) return;
  int32_t& slot = slot_[static_cast<size_t>(cell)];
  if (slot < 0) {
    slot = static_cast<int32_t>(touched_.size());
    touched_.push_back(cell);
    if (accumulators_.size() < touched_.size()) accumulators_.emplace_back();
  }
  Accumulator& acc = accumulators_[static_cast<size_t>(slot)];
  ++acc.points;
  auto add = [&acc](uint32_t label, float value) {
    if (label == 0 || label > 255) return;
    for (LabelSum& s : acc.sums) {
      if (s.label == label) {
        ++s.count;
        s.sum += value;
        return;
      }
    }
    acc.sums.push_back({static_cast<uint8_t>(label), 1, value});
  };
  add(p.label, p.confidence);
  if (has_topk && options_.fusion == Fusion::kBayes) {
    add(p.label_alt[0], p.confidence_alt[0]);
    add(p.label_alt[1], p.confidence_alt[1]);
  }
}

void Integrator::Integrate(const cloud::AnnotatedCloud& cloud, std::vector<VoxelUpdate>* updates) {
  const Eigen::Vector3d o = cloud.T_W_C.translation();
  const octomap::point3d origin(static_cast<float>(o.x()), static_cast<float>(o.y()),
                                static_cast<float>(o.z()));
  octomap::OcTreeKey origin_key;
  if (!tree_.coordToKeyChecked(origin, origin_key)) {
    throw Error("", "VIEWPOINT", "sensor origin lies outside the map's extent");
  }
  ResetGrid(origin_key);

  auto mark_free = [this](const octomap::OcTreeKey& key) {
    const int64_t cell = Index(key);
    if (cell >= 0 && state_[static_cast<size_t>(cell)] == 0)
      state_[static_cast<size_t>(cell)] = kFree;
  };
  const double max_range = options_.max_range;
  const double carve = options_.carve_range;
  for (const cloud::AnnotatedPoint& pt : cloud.points) {
    const octomap::point3d p(pt.p_W.x(), pt.p_W.y(), pt.p_W.z());
    const double distance = (p - origin).norm();
    if (distance <= max_range) {
      // A surface: free space up to it (or up to the carve range), the end voxel occupied.
      if (distance <= carve) {
        TraceRay(tree_, origin, p, mark_free);
      } else {
        TraceRay(tree_, origin, origin + (p - origin).normalized() * static_cast<float>(carve),
                 mark_free);
      }
      octomap::OcTreeKey key;
      if (tree_.coordToKeyChecked(p, key)) {
        const int64_t cell = Index(key);
        if (cell < 0) throw Error("", "points", "point outside the per-frame grid");
        state_[static_cast<size_t>(cell)] = kOccupied;
        Observe(cell, pt, cloud.has_topk);
      }
    } else if (options_.carve_far_points) {
      // No surface within range: carve along the ray only (OctoMap's maxrange behaviour).
      TraceRay(tree_, origin, origin + (p - origin).normalized() * static_cast<float>(carve),
               mark_free);
    }
  }
  // Endpoints marked after free cells of later rays must stay occupied: the marking above only
  // downgrades untouched cells, so occupied wins regardless of ray order.

  octomap::OcTreeKey key;
  for (int x = 0; x < side_; ++x) {
    for (int y = 0; y < side_; ++y) {
      const int64_t row = (static_cast<int64_t>(x) * side_ + y) * side_;
      for (int z = 0; z < side_; ++z) {
        const uint8_t state = state_[static_cast<size_t>(row + z)];
        if (state == 0) continue;
        key[0] = static_cast<octomap::key_type>(base_[0] + x);
        key[1] = static_cast<octomap::key_type>(base_[1] + y);
        key[2] = static_cast<octomap::key_type>(base_[2] + z);
        if (state == kFree) {
          tree_.updateNode(key, false);
          continue;
        }
        SemanticOcTreeNode* node = tree_.updateNode(key, true);
        if (node == nullptr) continue;
        if (node->visits < UINT16_MAX) ++node->visits;
        const int32_t slot = slot_[static_cast<size_t>(row + z)];
        if (slot < 0) continue;  // a surface without a label
        VoxelUpdate update;
        update.key = key;
        FuseVoxel(*node, accumulators_[static_cast<size_t>(slot)], update);
        update.visits = node->visits;
        update.occupancy = static_cast<float>(node->getOccupancy());
        if (updates != nullptr) updates->push_back(update);
      }
    }
  }
}

void Integrator::FuseVoxel(SemanticOcTreeNode& node, const Accumulator& acc, VoxelUpdate& update) {
  if (options_.fusion == Fusion::kMax) {
    // The class with the largest summed confidence (ties: lower class), its mean confidence.
    const LabelSum* best = &acc.sums.front();
    for (const LabelSum& s : acc.sums) {
      if (s.sum > best->sum || (s.sum == best->sum && s.label < best->label)) best = &s;
    }
    update.observed_label = best->label;
    update.observed_confidence = best->sum / static_cast<float>(best->count);
    FuseMax(node.label, node.confidence, update.observed_label, update.observed_confidence,
            options_.max_penalty);
  } else {
    // The mean of the points' distributions, truncated to the top k.
    std::vector<LabelSum> ranked = acc.sums;
    std::sort(ranked.begin(), ranked.end(), [](const LabelSum& a, const LabelSum& b) {
      return a.sum != b.sum ? a.sum > b.sum : a.label < b.label;
    });
    TopK observed;
    for (size_t r = 0; r < ranked.size() && r < static_cast<size_t>(TopK::kSize); ++r) {
      observed.label[r] = ranked[r].label;
      observed.prob[r] = ranked[r].sum / static_cast<float>(acc.points);
    }
    update.observed_label = observed.label[0];
    update.observed_confidence = observed.prob[0];
    TopK& voxel = tree_.MutableTopK(node);
    FuseBayes(voxel, observed, options_.num_classes, options_.bayes_floor);
    node.label = voxel.label[0];
    node.confidence = voxel.prob[0];
  }
  update.fused_label = node.label;
  update.fused_confidence = node.confidence;
}

}  // namespace semexp::map
