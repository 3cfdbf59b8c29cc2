#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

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

// The fast evaluator (the default). Built once per planning iteration: it copies the exploration
// box, plus one voxel of margin so that every line of sight from a view inside the box stays in
// the copy, into flat arrays. A query casts rays from the view through a regular grid on the
// image plane x = 1 of the body frame, spacing δ, so that at distance d <= range adjacent rays are
// d·δ <= spacing · res apart. Each voxel whose centre passes the exhaustive evaluator's Frustum
// test is decided by one ray, the grid ray nearest to the centre's own line of sight (within
// sin θ <= δ/√2, hence inside the voxel): it is visible when that ray reaches it, with that ray's
// P_vis. Rays are traced by a 3D DDA with TraceRay's arithmetic and stop at the range, at the edge
// of the copy, or after the first occupied voxel. With levels L > 1, grid ℓ (δ_ℓ = 2^(L-1-ℓ) δ)
// runs to t_ℓ = range / 2^(L-1-ℓ), where each ray hands its P_vis to the 4 nearest rays of grid
// ℓ + 1, and a voxel is decided by the grid whose reach holds its centre's distance.
// Not thread-safe: queries reuse scratch arrays (use one evaluator per thread).
class RaycastEvaluator {
 public:
  RaycastEvaluator(const map::SemanticOcTree& tree, const world::Aabb& bounds_W,
                   const ViewModel& model, const RaycastOptions& options = {});

  VisibleSet Visible(const View& view) const;
  void Visible(const View& view, VisibleSet& out) const;  // reuses `out`'s storage

  int num_levels() const { return static_cast<int>(levels_.size()); }
  size_t num_rays() const;  // rays of the finest grid (the most a query traces)
  const DenseMap& dense_map() const { return map_; }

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
  // Per-cell data the DDA touches: 16 bytes, four to a cache line.
  struct TraceCell {
    float keep = 0.5F;   // 1 - P_occ (unknown: 0.5); kBlocks when occupied
    float p_vis = 0;     // this query: P_vis along the cell's ray, once counted
    uint32_t stamp = 0;  // query that last touched the cell
    uint32_t ray = 0;    // this query: the ray that decides the cell, or kNoRay
  };
  static constexpr float kBlocks = -1;            // keep of an occupied cell: the ray stops
  static constexpr uint32_t kNoRay = 0xFFFFFFFF;  // outside the box or the frustum

  struct Query;
  void TraceTree(const Query& q, int level, int iu, int iv, double t_start, double p_vis) const;
  bool Segment(const Query& q, const Eigen::Vector3d& dir_W, uint32_t ray, double t_start,
               double t_end, double& p_vis) const;
  // The ray nearest to the line of sight of a voxel centre at w_W from the view (kNoRay when the
  // centre is outside the frustum).
  uint32_t NearestRay(const Query& q, const Eigen::Vector3d& w_W) const;

  world::Aabb bounds_W_;
  ViewModel model_;
  double resolution_;
  DenseMap map_;
  std::vector<double> centre_W_[3];  // voxel centre coordinate per cell index and axis
  int dims_[3] = {0, 0, 0};
  int inside_lo_[3] = {0, 0, 0};  // cell index range of the voxels inside the box (the copy adds a
  int inside_hi_[3] = {0, 0, 0};  // one-voxel margin)
  ptrdiff_t stride_[3] = {0, 0, 0};
  std::vector<Grid> levels_;  // coarse to fine

  mutable std::vector<TraceCell> trace_;
  mutable std::vector<double> rel_[3];      // centre - view position, per axis (this query)
  mutable std::vector<uint64_t> hit_bits_;  // cells counted this query
  mutable size_t hit_lo_ = 0;               // range of words of hit_bits_ in use
  mutable size_t hit_hi_ = 0;
  mutable uint32_t stamp_ = 0;
};

}  // namespace semexp::planner
