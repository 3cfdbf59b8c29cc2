#pragma once

// OctoMap's key header uses uint16_t, size_t and std::vector without including their headers.
#include <cstddef>
#include <cstdint>
#include <vector>

#include <octomap/OcTreeKey.h>

#include <vector>

#include "pipeline/map/semantic_octree.h"
#include "pipeline/planner/view.h"
#include "pipeline/world/world.h"

namespace semexp::planner {

// An inclusive box of voxel keys.
struct KeyBox {
  octomap::OcTreeKey min;
  octomap::OcTreeKey max;
  bool empty = true;

  bool Contains(const octomap::OcTreeKey& k) const {
    return !empty && k[0] >= min[0] && k[0] <= max[0] && k[1] >= min[1] && k[1] <= max[1] &&
           k[2] >= min[2] && k[2] <= max[2];
  }
};

// The keys of the voxels whose centres lie inside `bounds_W` (faces included): the voxels that
// can count as visible. Throws Error when the box leaves the tree's key range.
KeyBox BoundsKeys(const map::SemanticOcTree& tree, const world::Aabb& bounds_W);

// `box` grown by `margin` voxels on every side (clamped to the key range).
KeyBox Grow(const KeyBox& box, int margin);

// A flat copy of the tree's voxels in a key box (pruned leaves expanded, missing = unknown),
// built once per planning iteration so that many views can be traced without tree lookups.
// Index order is lexicographic in the key (key[2] fastest), the order of VisibleSet.
class DenseMap {
 public:
  struct Cell {
    float p_occ = 0.5F;  // 0.5 when unknown
    float confidence = 0;
    uint16_t visits = 0;
    uint8_t label = 0;
    VoxelState state = VoxelState::kUnknown;
  };

  DenseMap(const map::SemanticOcTree& tree, const KeyBox& box);

  const KeyBox& box() const { return box_; }
  int size(int axis) const { return dims_[axis]; }
  size_t num_cells() const { return cells_.size(); }
  bool Contains(const octomap::OcTreeKey& key) const { return box_.Contains(key); }

  size_t Index(const octomap::OcTreeKey& key) const {
    return (static_cast<size_t>(key[0] - box_.min[0]) * dims_[1] + (key[1] - box_.min[1])) *
               dims_[2] +
           (key[2] - box_.min[2]);
  }
  octomap::OcTreeKey KeyOf(size_t index) const;
  const Cell& at(size_t index) const { return cells_[index]; }
  const Cell& at(const octomap::OcTreeKey& key) const { return cells_[Index(key)]; }

 private:
  KeyBox box_;
  int dims_[3] = {0, 0, 0};
  std::vector<Cell> cells_;
};

}  // namespace semexp::planner
