#include "pipeline/metrics/voxel_counts.h"

#include <algorithm>
#include <cmath>

namespace semexp::metrics {
namespace {

// First and last key (inclusive) whose voxel centre lies in [lo, hi] along one axis.
std::pair<int64_t, int64_t> KeyRange(const map::SemanticOcTree& tree, double lo, double hi) {
  const double res = tree.getResolution();
  const int64_t offset = 32768;  // OctoMap's tree_max_val at depth 16
  return {static_cast<int64_t>(std::ceil(lo / res - 0.5)) + offset,
          static_cast<int64_t>(std::floor(hi / res - 0.5)) + offset};
}

}  // namespace

VoxelCounts CountVoxels(const map::SemanticOcTree& tree, const world::Aabb& box_W,
                        double confidence_threshold) {
  VoxelCounts counts;
  std::pair<int64_t, int64_t> range[3];
  uint64_t total = 1;
  for (int i = 0; i < 3; ++i) {
    range[i] = KeyRange(tree, box_W.min[i], box_W.max[i]);
    if (range[i].second < range[i].first) return counts;
    total *= static_cast<uint64_t>(range[i].second - range[i].first + 1);
  }
  if (tree.getRoot() == nullptr) {
    counts.unknown = total;
    return counts;
  }
  octomap::OcTreeKey lo;
  octomap::OcTreeKey hi;
  for (unsigned i = 0; i < 3; ++i) {
    lo[i] = static_cast<octomap::key_type>(range[i].first);
    hi[i] = static_cast<octomap::key_type>(range[i].second);
  }
  uint64_t known = 0;
  for (auto it = tree.begin_leafs_bbx(lo, hi), end = tree.end_leafs_bbx(); it != end; ++it) {
    // A leaf at depth d covers 2^(16-d) keys per axis; clip them to the box.
    const int64_t size = int64_t{1} << (16 - it.getDepth());
    uint64_t voxels = 1;
    for (unsigned i = 0; i < 3; ++i) {
      const int64_t base = static_cast<int64_t>(it.getKey()[i]) & ~(size - 1);
      const int64_t a = std::max(base, range[i].first);
      const int64_t b = std::min(base + size - 1, range[i].second);
      voxels *= b >= a ? static_cast<uint64_t>(b - a + 1) : 0;
    }
    if (voxels == 0) continue;
    known += voxels;
    if (!tree.isNodeOccupied(*it)) {
      counts.free += voxels;
    } else if (it->label == 0) {
      counts.occupied_unlabelled += voxels;
    } else if (it->confidence < static_cast<float>(confidence_threshold)) {  // node precision
      counts.occupied_low_confidence += voxels;
    } else {
      counts.occupied_high_confidence += voxels;
    }
  }
  counts.unknown = total - known;
  return counts;
}

}  // namespace semexp::metrics
