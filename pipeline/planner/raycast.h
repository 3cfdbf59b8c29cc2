#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "pipeline/map/map_change.h"
#include "pipeline/map/semantic_octree.h"
#include "pipeline/planner/dense_map.h"
#include "pipeline/planner/view.h"
#include "pipeline/world/world.h"

namespace semexp::planner {

// Options of the raycast evaluator.
struct RaycastOptions {
  // Ray spacing at the full range, in voxels: the image-plane grid has δ = spacing · res / range.
  // Up to 1/√2 every voxel centre of the frustum has a ray through its voxel; 0.7 is the limit.
  double spacing = 0.6;
  // Ray grids. 1: every ray runs from the view to the range (best agreement with exhaustive).
  // L > 1: coarser grids near the view, each ray splitting into 4 where its grid stops being fine
  // enough (about 2x faster in rooms, a few % less agreement); capped so that the coarsest grid
  // still reaches 4 voxels.
  int levels = 1;
  void Check() const;  // throws UsageError naming --ray-spacing or --ray-levels
};

// The part of the raycast evaluator that follows the map: a flat copy of the exploration box,
// plus one voxel of margin so that every line of sight from a view inside the box stays in the
// copy, and per cell what a ray multiplies its P_vis by. Built once, brought up to date after
// each frame by Update, and read (never written) by the evaluators of any number of threads.
class RaycastMap {
 public:
  RaycastMap(const map::SemanticOcTree& tree, const world::Aabb& bounds_W);

  // Refreshes the cells under `changes` from `tree`, which must already hold the state after all
  // of them (see DenseMap::Update). Not while an evaluator on this map is running a query.
  void Update(const map::SemanticOcTree& tree, const std::vector<map::NodeChange>& changes);

  const world::Aabb& bounds_W() const { return bounds_W_; }
  double resolution() const { return resolution_; }
  const DenseMap& dense_map() const { return map_; }
  bool empty() const { return keep_.empty(); }

 private:
  friend class RaycastEvaluator;
  static constexpr float kBlocks = -1;  // keep of an occupied cell: the ray stops
  static float Keep(const DenseMap::Cell& cell) {
    return cell.state == VoxelState::kOccupied ? kBlocks : 1.0F - cell.p_occ;
  }

  world::Aabb bounds_W_;
  double resolution_;
  DenseMap map_;
  std::vector<float> keep_;          // per cell: 1 - P_occ (unknown: 0.5); kBlocks when occupied
  std::vector<double> centre_W_[3];  // voxel centre coordinate per cell index and axis
  int dims_[3] = {0, 0, 0};
  int inside_lo_[3] = {0, 0, 0};  // cell index range of the voxels inside the box (the copy adds a
  int inside_hi_[3] = {0, 0, 0};  // one-voxel margin)
  ptrdiff_t stride_[3] = {0, 0, 0};
  std::vector<KeyBox> refreshed_;  // Update's scratch
};

// The fast evaluator (the default), tracing rays through a RaycastMap. A query casts rays from
// the view through a regular grid on the image plane x = 1 of the body frame, spacing δ, so that
// at distance d <= range adjacent rays are d·δ <= spacing · res apart. Each voxel whose centre
// passes the exhaustive evaluator's Frustum test is decided by one ray, the grid ray nearest to
// the centre's own line of sight (within sin θ <= δ/√2, hence inside the voxel): it is visible when
// that ray reaches it, with that ray's P_vis. Rays are traced by a 3D DDA with TraceRay's
// arithmetic and stop at the range, at the edge of the copy, or after the first occupied voxel.
// With levels L > 1, grid ℓ (δ_ℓ = 2^(L-1-ℓ) δ) runs to t_ℓ = range / 2^(L-1-ℓ), where each ray
// hands its P_vis to the 4 nearest rays of grid ℓ + 1, and a voxel is decided by the grid whose
// reach holds its centre's distance.
// Not thread-safe: queries reuse scratch arrays (use one evaluator per thread; evaluators on
// different threads may share one RaycastMap).
class RaycastEvaluator {
 public:
  // One-shot: copies the box of `tree` into a map of its own (as RaycastMap does).
  RaycastEvaluator(const map::SemanticOcTree& tree, const world::Aabb& bounds_W,
                   const ViewModel& model, const RaycastOptions& options = {});
  // On a shared map, which must outlive the evaluator; queries see its updates.
  RaycastEvaluator(const RaycastMap& map, const ViewModel& model,
                   const RaycastOptions& options = {});

  // Updates the map the evaluator owns (one-shot constructor; with a shared map, update that map
  // instead: this throws std::logic_error).
  void Update(const map::SemanticOcTree& tree, const std::vector<map::NodeChange>& changes);

  VisibleSet Visible(const View& view) const;
  void Visible(const View& view, VisibleSet& out) const;  // reuses `out`'s storage

  int num_levels() const { return static_cast<int>(levels_.size()); }
  size_t num_rays() const;  // rays of the finest grid (the most a query traces)
  const DenseMap& dense_map() const { return map_->dense_map(); }
  const RaycastMap& map() const { return *map_; }

 private:
  // One ray grid: n_u x n_v directions, spacing delta on the image plane, traced to t_end.
  struct Grid {
    double delta = 0;
    double t_end = 0;
    int n_u = 0;
    int n_v = 0;
    uint32_t first_id = 0;                // ray ids of this grid: first_id + iv * n_u + iu
    std::vector<Eigen::Vector3d> dirs_B;  // unit, body frame (x forward, y left, z up); v-major
    std::vector<uint8_t> needed;          // 0: no voxel of the frustum has it as nearest ray
  };
  // A query's scratch per cell.
  struct TraceCell {
    float p_vis = 0;     // P_vis along the cell's ray, once counted
    uint32_t stamp = 0;  // query that last touched the cell
    uint32_t ray = 0;    // the ray that decides the cell, or kNoRay
  };
  static constexpr uint32_t kNoRay = 0xFFFFFFFF;  // outside the box or the frustum

  struct Query;
  void Init(const RaycastOptions& options);
  void TraceTree(const Query& q, int level, int iu, int iv, double t_start, double p_vis) const;
  bool Segment(const Query& q, const Eigen::Vector3d& dir_W, uint32_t ray, double t_start,
               double t_end, double& p_vis) const;
  // The ray nearest to the line of sight of a voxel centre at w_W from the view (kNoRay when the
  // centre is outside the frustum).
  uint32_t NearestRay(const Query& q, const Eigen::Vector3d& w_W) const;

  std::unique_ptr<RaycastMap> owned_;  // one-shot constructor
  const RaycastMap* map_;
  ViewModel model_;
  std::vector<Grid> levels_;  // coarse to fine

  mutable std::vector<TraceCell> trace_;
  mutable std::vector<double> rel_[3];      // centre - view position, per axis (this query)
  mutable std::vector<uint64_t> hit_bits_;  // cells counted this query
  mutable size_t hit_lo_ = 0;               // range of words of hit_bits_ in use
  mutable size_t hit_hi_ = 0;
  mutable uint32_t stamp_ = 0;
};

}  // namespace semexp::planner
