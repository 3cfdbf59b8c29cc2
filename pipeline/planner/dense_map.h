#pragma once

// OctoMap's key header uses uint16_t, size_t and std::vector without including their headers.
#include <cstddef>
#include <cstdint>
#include <vector>

#include <octomap/OcTreeKey.h>

#include "pipeline/map/map_change.h"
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

// The boxes of `a` and `b` in common (empty when disjoint or either is empty).
KeyBox Intersect(const KeyBox& a, const KeyBox& b);

// The keys of the voxels below the node of depth `depth` (0 = root .. 16 = voxel) holding `key`.
KeyBox NodeKeys(const octomap::OcTreeKey& key, unsigned depth);

// A flat copy of the tree's voxels in a key box (pruned leaves expanded, missing = unknown), so
// that many views can be traced without tree lookups; built once and kept in step with the tree
// by Update. Index order is lexicographic in the key (key[2] fastest), the order of VisibleSet.
class DenseMap {
 public:
  struct Cell {
    float p_occ = 0.5F;  // 0.5 when unknown
    float confidence = 0;
    uint16_t visits = 0;
    uint8_t label = 0;
    VoxelState state = VoxelState::kUnknown;
    bool operator==(const Cell&) const = default;
  };

  DenseMap(const map::SemanticOcTree& tree, const KeyBox& box);

  // Brings the copy up to the tree's current state after `changes`: every cell under each
  // change's node (key, depth) that lies in the box is read again from `tree`, which must already
  // hold the state after all of them (one frame's changes, or several frames' concatenated in
  // order). Cells under no change are left alone, so the result equals a copy built afresh as
  // long as every voxel whose state changed since the copy was made lies under some change.
  // Appends to `refreshed`, when given, the part of the box each change covered (none for changes
  // outside the box).
  void Update(const map::SemanticOcTree& tree, const std::vector<map::NodeChange>& changes,
              std::vector<KeyBox>* refreshed = nullptr);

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
  const std::vector<Cell>& cells() const { return cells_; }

 private:
  void Fill(const map::SemanticOcTree& tree, const map::SemanticOcTreeNode* node, unsigned depth,
            const int corner[3], const KeyBox& keys);
  void Set(const KeyBox& keys, const Cell& cell);

  KeyBox box_;
  int dims_[3] = {0, 0, 0};
  std::vector<Cell> cells_;
};

}  // namespace semexp::planner
