#include "pipeline/planner/dense_map.h"

#include <algorithm>
#include <cmath>

#include "pipeline/core/error.h"

namespace semexp::planner {

KeyBox BoundsKeys(const map::SemanticOcTree& tree, const world::Aabb& bounds_W) {
  KeyBox box;
  box.empty = false;
  for (int a = 0; a < 3; ++a) {
    octomap::key_type lo = 0;
    octomap::key_type hi = 0;
    if (!tree.coordToKeyChecked(bounds_W.min[a], lo) ||
        !tree.coordToKeyChecked(bounds_W.max[a], hi)) {
      throw Error("", "bounds", "exploration box leaves the map's key range");
    }
    // The voxel holding a face may have its centre outside the box: step inwards.
    int first = lo;
    int last = hi;
    if (tree.keyToCoord(lo) < bounds_W.min[a]) ++first;
    if (tree.keyToCoord(hi) > bounds_W.max[a]) --last;
    if (first > last) {
      box.empty = true;
      first = last = lo;
    }
    box.min[a] = static_cast<octomap::key_type>(first);
    box.max[a] = static_cast<octomap::key_type>(last);
  }
  return box;
}

KeyBox Grow(const KeyBox& box, int margin) {
  KeyBox grown = box;
  if (box.empty) return grown;
  for (int a = 0; a < 3; ++a) {
    grown.min[a] = static_cast<octomap::key_type>(std::max(0, box.min[a] - margin));
    grown.max[a] = static_cast<octomap::key_type>(std::min(65535, box.max[a] + margin));
  }
  return grown;
}

DenseMap::DenseMap(const map::SemanticOcTree& tree, const KeyBox& box) : box_(box) {
  if (box.empty) return;
  for (int a = 0; a < 3; ++a) dims_[a] = box.max[a] - box.min[a] + 1;
  cells_.assign(static_cast<size_t>(dims_[0]) * dims_[1] * dims_[2], Cell{});
  const unsigned depth = tree.getTreeDepth();
  for (auto it = tree.begin_leafs_bbx(box.min, box.max), end = tree.end_leafs_bbx(); it != end;
       ++it) {
    VisibleVoxel voxel;
    ReadVoxel(tree, &*it, voxel);
    const Cell cell{voxel.p_occ, voxel.confidence, voxel.visits, voxel.label, voxel.state};
    // A leaf above the finest depth (pruned) covers 2^(depth - its depth) keys per axis.
    const int span = 1 << (depth - it.getDepth());
    const octomap::OcTreeKey corner = it.getIndexKey();
    int lo[3];
    int hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::max<int>(corner[a], box.min[a]);
      hi[a] = std::min<int>(corner[a] + span - 1, box.max[a]);
    }
    for (int x = lo[0]; x <= hi[0]; ++x) {
      for (int y = lo[1]; y <= hi[1]; ++y) {
        const size_t row =
            (static_cast<size_t>(x - box.min[0]) * dims_[1] + (y - box.min[1])) * dims_[2];
        for (int z = lo[2]; z <= hi[2]; ++z) cells_[row + (z - box.min[2])] = cell;
      }
    }
  }
}

octomap::OcTreeKey DenseMap::KeyOf(size_t index) const {
  const auto z = static_cast<int>(index % dims_[2]);
  index /= dims_[2];
  const auto y = static_cast<int>(index % dims_[1]);
  const auto x = static_cast<int>(index / dims_[1]);
  return octomap::OcTreeKey(static_cast<octomap::key_type>(box_.min[0] + x),
                            static_cast<octomap::key_type>(box_.min[1] + y),
                            static_cast<octomap::key_type>(box_.min[2] + z));
}

}  // namespace semexp::planner
