#include "pipeline/map/integrator.h"

#include <algorithm>
#include <cmath>

#include "pipeline/core/error.h"
#include "pipeline/core/parallel.h"
#include "pipeline/map/fusion.h"
#include "pipeline/map/grid_ray_avx2.h"

namespace semexp::map {
namespace {

constexpr uint8_t kFree = 1;
constexpr uint8_t kOccupied = 2;
// What a point is (RayScratch::surface).
constexpr uint8_t kNoSurface = 0;      // beyond max_range
constexpr uint8_t kSurfaceAtEnd = 1;   // a surface, its ray ends at it
constexpr uint8_t kSurfaceBeyond = 2;  // a surface beyond the carve range, its ray truncated

}  // namespace

void ApplyCompat(Compat compat, IntegratorOptions& options) {
  if (compat == Compat::kSeedCode) {
    // The authors' octomap generator: free space carved to 3 m, points beyond range dropped.
    options.carve_range = std::min(3.0, options.max_range);
    options.carve_far_points = false;
    options.visits_reset = true;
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
  if (threads < 1 || threads > 16) throw UsageError("--threads", "expected 1 to 16");
}

Integrator::Integrator(SemanticOcTree& tree, const IntegratorOptions& options)
    : tree_(tree), options_(options) {
  tree_.setProbHit(options.prob_hit);
  tree_.setProbMiss(options.prob_miss);
  tree_.setClampingThresMin(options.clamp_min);
  tree_.setClampingThresMax(options.clamp_max);
  tree_.setOccupancyThres(options.occupancy_threshold);
  // Every key a frame touches lies within max_range of the sensor, plus a voxel of rounding and
  // the two cells TraceRayInGrid keeps free at the edge.
  half_ = static_cast<int>(std::ceil(options.max_range / options.resolution)) + 3;
  side_ = 2 * half_ + 1;
  grid_.side = side_;
  grid_.stride[2] = 1;
  grid_.stride[1] = side_;
  grid_.stride[0] = static_cast<int64_t>(side_) * side_;
  const size_t cells = static_cast<size_t>(side_) * side_ * side_;
  // One byte past the cells in each marking grid: the spare that AVX2 lanes without a cell write.
  spare_cell_ = static_cast<int64_t>(cells);
  state_.assign(cells + 1, 0);
  slot_.assign(cells, -1);
  free_.resize(static_cast<size_t>(std::max(0, options.threads - 1)));
  for (auto& grid : free_) grid.assign(cells + 1, 0);
  scratch_.resize(free_.size() + 1);
}

void Integrator::ResetGrid(const octomap::OcTreeKey& centre) {
  std::fill(state_.begin(), state_.end(), 0);
  for (auto& grid : free_) std::fill(grid.begin(), grid.end(), 0);
  for (int64_t cell : touched_) slot_[static_cast<size_t>(cell)] = -1;
  touched_.clear();
  for (auto& acc : accumulators_) {
    acc.points = 0;
    acc.sums.clear();
  }
  for (unsigned i = 0; i < 3; ++i) grid_.base[i] = std::max(0, static_cast<int>(centre[i]) - half_);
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

void Integrator::TraceRange(const cloud::AnnotatedCloud& cloud, const octomap::point3d& origin,
                            const octomap::OcTreeKey& origin_key, size_t begin, size_t end,
                            uint8_t* free, RayScratch& scratch) {
  const double max_range = options_.max_range;
  const double carve = options_.carve_range;
  const auto carve_f = static_cast<float>(carve);
  // Where each ray ends: at a surface within the carve range, else truncated to it (points
  // beyond max_range only when they carve).
  scratch.ends.clear();
  scratch.surface.clear();
  for (size_t i = begin; i < end; ++i) {
    const cloud::AnnotatedPoint& pt = cloud.points[i];
    const octomap::point3d p(pt.p_W.x(), pt.p_W.y(), pt.p_W.z());
    const double distance = (p - origin).norm();
    const bool surface = distance <= max_range;
    const bool at_end = surface && distance <= carve;
    scratch.surface.push_back(at_end ? kSurfaceAtEnd : (surface ? kSurfaceBeyond : kNoSurface));
    if (at_end) {
      scratch.ends.push_back(p);
    } else if (surface || options_.carve_far_points) {
      // No surface within the carve range: carve along the ray only (OctoMap's maxrange).
      scratch.ends.push_back(origin + (p - origin).normalized() * carve_f);
    } else {
      scratch.ends.push_back(origin);  // the authors' code ignores far points: nothing to trace
    }
  }
  const size_t n = scratch.ends.size();
  scratch.results.resize(n);
  scratch.keys.resize(n);
  if (HasAvx2()) {
    MarkRaysInGridAvx2(tree_, grid_, origin, origin_key, scratch.ends.data(), n,
                       scratch.results.data(), scratch.keys.data(), free, spare_cell_);
  } else {
    TraceRaysInGrid(tree_, grid_, origin, origin_key, scratch.ends.data(), n,
                    scratch.results.data(), scratch.keys.data(),
                    [free](int64_t cell) { free[cell] = kFree; });
  }

  for (size_t r = 0; r < n; ++r) {
    // Rays whose ends lie at the grid's edge (never at 0.15 m / 5 m; kept for safety) go through
    // TraceRay with a checked index.
    if (scratch.results[r] == GridRay::kOutsideGrid) {
      TraceRay(tree_, origin, scratch.ends[r], [this, free](const octomap::OcTreeKey& key) {
        const int64_t cell = Index(key);
        if (cell >= 0) free[cell] = kFree;
      });
    }
    int64_t end_cell = -1;
    if (scratch.surface[r] != kNoSurface) {
      // A ray to the surface itself already found the surface's key.
      octomap::OcTreeKey key = scratch.keys[r];
      bool inside = scratch.results[r] != GridRay::kOutsideTree;
      if (scratch.surface[r] == kSurfaceBeyond) {
        const Eigen::Vector3f& p_W = cloud.points[begin + r].p_W;
        inside = tree_.coordToKeyChecked(octomap::point3d(p_W.x(), p_W.y(), p_W.z()), key);
      }
      if (inside) {
        end_cell = Index(key);
        if (end_cell < 0) end_cell = -2;
      }
    }
    end_cell_[begin + r] = end_cell;
  }
}

void Integrator::Integrate(const cloud::AnnotatedCloud& cloud, std::vector<VoxelUpdate>* updates,
                           std::vector<NodeChange>* changes) {
  const Eigen::Vector3d o = cloud.T_W_C.translation();
  const octomap::point3d origin(static_cast<float>(o.x()), static_cast<float>(o.y()),
                                static_cast<float>(o.z()));
  octomap::OcTreeKey origin_key;
  if (!tree_.coordToKeyChecked(origin, origin_key)) {
    throw Error("", "VIEWPOINT", "sensor origin lies outside the map's extent");
  }
  ResetGrid(origin_key);

  // Free space: contiguous ranges of rays, one per thread, each into its own grid.
  const size_t n = cloud.points.size();
  end_cell_.resize(n);
  const size_t parts = free_.size() + 1;
  RunInParallel(static_cast<int>(parts), [&](int part) {
    const auto t = static_cast<size_t>(part);
    TraceRange(cloud, origin, origin_key, n * t / parts, n * (t + 1) / parts,
               t == 0 ? state_.data() : free_[t - 1].data(), scratch_[t]);
  });
  for (const auto& grid : free_) {
    for (size_t c = 0; c < grid.size(); ++c) state_[c] |= grid[c];
  }
  // Surfaces in point order (the semantic aggregation is order-dependent); occupied wins.
  for (size_t i = 0; i < n; ++i) {
    const int64_t cell = end_cell_[i];
    if (cell == -1) continue;
    if (cell < 0) throw Error("", "points", "point outside the per-frame grid");
    state_[static_cast<size_t>(cell)] = kOccupied;
    Observe(cell, cloud.points[i], cloud.has_topk);
  }

  if (changes != nullptr) {
    UpdateTree<true>(updates, changes);
  } else {
    UpdateTree<false>(updates, nullptr);
  }
}

// The tree updates of the frame's marked cells, in key order. Without a change list (kLog false)
// this is OctoMap's updateNode itself; with one, UpdateOccupancy, which is updateNode reporting
// what it did (the two trees are identical: tests/map).
template <bool kLog>
void Integrator::UpdateTree(std::vector<VoxelUpdate>* updates, std::vector<NodeChange>* changes) {
  octomap::OcTreeKey key;
  for (int x = 0; x < side_; ++x) {
    for (int y = 0; y < side_; ++y) {
      const int64_t row = (static_cast<int64_t>(x) * side_ + y) * side_;
      for (int z = 0; z < side_; ++z) {
        const uint8_t state = state_[static_cast<size_t>(row + z)];
        if (state == 0) continue;
        key[0] = static_cast<octomap::key_type>(grid_.base[0] + x);
        key[1] = static_cast<octomap::key_type>(grid_.base[1] + y);
        key[2] = static_cast<octomap::key_type>(grid_.base[2] + z);
        if (state == kFree) {
          if constexpr (kLog) {
            const SemanticOcTree::Update u = tree_.UpdateOccupancy(key, false);
            if (u.changed) {
              NodeChange& change = changes->emplace_back();
              change.kind = NodeChange::Kind::kFree;
              change.key = key;
              change.depth = static_cast<uint8_t>(u.depth);
              change.log_odds = u.node->getLogOdds();
            }
          } else {
            tree_.updateNode(key, false);
          }
          continue;
        }
        SemanticOcTree::Update u;
        if constexpr (kLog) {
          u = tree_.UpdateOccupancy(key, true);
        } else {
          u.node = tree_.updateNode(key, true);
        }
        SemanticOcTreeNode* node = u.node;
        if (node == nullptr) continue;
        if (node->visits < UINT16_MAX) ++node->visits;
        const int32_t slot = slot_[static_cast<size_t>(row + z)];
        if (slot >= 0) {  // else a surface without a label
          VoxelUpdate update;
          update.key = key;
          const uint8_t label_before = node->label;
          FuseVoxel(*node, accumulators_[static_cast<size_t>(slot)], update);
          if (options_.visits_reset && label_before != 0 && update.observed_label == label_before) {
            node->visits = 0;
          }
          update.visits = node->visits;
          update.occupancy = static_cast<float>(node->getOccupancy());
          if (updates != nullptr) updates->push_back(update);
        }
        if constexpr (kLog) AppendOccupiedChange(key, u, slot >= 0, *changes);
      }
    }
  }
}

void Integrator::AppendOccupiedChange(const octomap::OcTreeKey& key,
                                      const SemanticOcTree::Update& u, bool fused,
                                      std::vector<NodeChange>& changes) const {
  const SemanticOcTreeNode& node = *u.node;
  NodeChange& change = changes.emplace_back();
  change.kind = u.changed ? NodeChange::Kind::kOccupied : NodeChange::Kind::kSemantics;
  change.key = key;
  change.depth = static_cast<uint8_t>(u.depth);
  if (u.changed) change.log_odds = node.getLogOdds();  // else unchanged, and not logged
  change.label = node.label;
  change.visits = node.visits;
  change.confidence = node.confidence;
  if (fused && options_.fusion == Fusion::kBayes) {
    change.has_topk = true;
    change.topk = *tree_.FindTopK(node);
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
