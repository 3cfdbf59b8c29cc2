#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <octomap/OcTreeKey.h>

#include "pipeline/cloud/cloud.h"
#include "pipeline/map/grid_ray.h"
#include "pipeline/map/map_change.h"
#include "pipeline/map/semantic_octree.h"

namespace semexp::map {

enum class Fusion { kMax, kBayes };

// kSeedCode: the authors' map quirks (free space carved to 3 m, points beyond range ignored).
enum class Compat { kNone, kSeedCode };

// Occupancy and integration parameters (defaults = the paper; schemas/options.md).
struct IntegratorOptions {
  double resolution = 0.15;  // voxel edge (m)
  double prob_hit = 0.7;     // occupancy update of a ray's end voxel
  double prob_miss = 0.4;    // ... of the voxels a ray passes through
  double clamp_min = 0.12;   // occupancy clamping (OctoMap's)
  double clamp_max = 0.97;
  double occupancy_threshold = 0.5;  // occupied above this
  double max_range = 5.0;    // points farther than this are not surfaces; their rays are truncated
  double carve_range = 5.0;  // free space is carved up to this distance (authors' code: 3 m)
  bool carve_far_points = true;  // rays of points beyond max_range carve free space (OctoMap's
                                 // insertPointCloud); false = ignore them (authors' code)
  Fusion fusion = Fusion::kMax;
  float max_penalty = 0.9F;   // max fusion: confidence factor when classes disagree
  int num_classes = 150;      // label set size (Bayesian fusion's unlisted mass)
  float bayes_floor = 1e-3F;  // Bayesian fusion: smallest per-class factor
  int threads = 2;            // ray-tracing threads per frame; the map is identical for any count
  bool visits_reset = false;  // the authors' bug: a voxel's visits go back to 0 whenever it sees
                              // its own class again (so they stay below 3)

  void Check() const;  // throws UsageError naming the option
};

// Applies `compat` to `options`: kSeedCode is the authors' map (free space carved to 3 m, at most
// max_range; points beyond range ignored; visits reset); kNone leaves them as they are.
void ApplyCompat(Compat compat, IntegratorOptions& options);

// One semantic update of one voxel in one frame (the voxel_updates row).
struct VoxelUpdate {
  octomap::OcTreeKey key;
  uint8_t observed_label = 0;  // class id + 1 of this frame's aggregated observation
  float observed_confidence = 0;
  uint8_t fused_label = 0;  // the voxel after fusion
  float fused_confidence = 0;
  uint16_t visits = 0;
  float occupancy = 0;  // probability after the update
};

// Integrates annotated clouds into a SemanticOcTree, one frame at a time. Per frame: every ray is
// traced (exactly OctoMap's DDA) into a dense grid around the sensor, so free and occupied voxel
// sets are built without hashing; the rays are split into `threads` contiguous ranges, each
// marking its own grid (no shared cache lines), and the grids are OR-ed, so the free set does not
// depend on the split; endpoints are then marked in point order (occupied wins over free) and the
// tree is updated once per voxel in key order. Points of the frame that fall in one voxel make one
// semantic observation: the class with the largest summed confidence and the mean confidence of its
// points (Bayes: the mean of their top-k distributions).
class Integrator {
 public:
  Integrator(SemanticOcTree& tree, const IntegratorOptions& options);

  // Integrates one frame; appends its semantic updates (key order) to `updates` if given, and
  // to `changes` what each tree update changed, in the order applied (map_change.h), so that
  // ApplyChanges on the tree the frame started from gives this frame's tree.
  void Integrate(const cloud::AnnotatedCloud& cloud, std::vector<VoxelUpdate>* updates,
                 std::vector<NodeChange>* changes = nullptr);

 private:
  struct LabelSum {
    uint8_t label = 0;
    uint32_t count = 0;
    float sum = 0;
  };
  struct Accumulator {
    uint32_t points = 0;         // labelled points in the voxel
    std::vector<LabelSum> sums;  // per class
  };

  void ResetGrid(const octomap::OcTreeKey& centre);
  // Grid index of a key, or -1 when outside the grid.
  int64_t Index(const octomap::OcTreeKey& key) const { return grid_.Cell(key); }
  // Per tracing thread: the ray ends of its points and what tracing found.
  struct RayScratch {
    std::vector<octomap::point3d> ends;
    std::vector<GridRay> results;
    std::vector<octomap::OcTreeKey> keys;
    std::vector<uint8_t> surface;  // what each point is (integrator.cc: kNoSurface ...)
  };
  // Traces points [begin, end) of `cloud` into `free` (1 = free); end cells go to end_cell_.
  void TraceRange(const cloud::AnnotatedCloud& cloud, const octomap::point3d& origin,
                  const octomap::OcTreeKey& origin_key, size_t begin, size_t end, uint8_t* free,
                  RayScratch& scratch);
  void Observe(int64_t cell, const cloud::AnnotatedPoint& p, bool has_topk);
  template <bool kLog>
  void UpdateTree(std::vector<VoxelUpdate>* updates, std::vector<NodeChange>* changes);
  void FuseVoxel(SemanticOcTreeNode& node, const Accumulator& acc, VoxelUpdate& update);
  // The kOccupied (update descended) or kSemantics (early abort) entry of an occupied update,
  // with the node's state after visits and fusion (`fused`: the voxel had a labelled point).
  void AppendOccupiedChange(const octomap::OcTreeKey& key, const SemanticOcTree::Update& u,
                            bool fused, std::vector<NodeChange>& changes) const;

  SemanticOcTree& tree_;
  IntegratorOptions options_;
  int half_ = 0;                            // grid half-size in voxels
  int side_ = 0;                            // 2 * half + 1
  KeyGrid grid_;                            // the cube of cells around this frame's sensor
  int64_t spare_cell_ = 0;                  // index of the byte past the cells (grid_ray_avx2.h)
  std::vector<uint8_t> state_;              // per cell: 0 untouched, 1 free, 2 occupied; + spare
  std::vector<std::vector<uint8_t>> free_;  // per extra thread: its free marks
  std::vector<RayScratch> scratch_;         // per thread
  std::vector<int64_t> end_cell_;  // per point: its surface cell, -1 none, -2 outside the grid
  std::vector<int32_t> slot_;      // per cell: accumulator index or -1
  std::vector<Accumulator> accumulators_;
  std::vector<int64_t> touched_;  // cells whose slot_ is set
};

}  // namespace semexp::map
