#pragma once

#include <cstddef>  // OcTreeKey.h uses size_t without including it
#include <cstdint>
#include <vector>

#include <octomap/OcTreeKey.h>

#include "pipeline/map/semantic_octree.h"

namespace semexp::map {

// What one update of the integrator did to one node of the tree: an entry of the map-state log
// (schemas/map_log.md). Applied in order to the tree the frame started from (ApplyChanges), the
// entries of a frame give the tree the integrator left, node for node.
struct NodeChange {
  enum class Kind : uint8_t {
    kFree = 0,       // a free update that changed the voxel: tree.setNodeValue(key, log_odds)
    kOccupied = 1,   // an occupied update: setNodeValue(key, log_odds), then the semantics below
                     // on the node it returns (the voxel, or a pruned node that now holds it)
    kSemantics = 2,  // an occupied update whose occupancy was already clamped: only the semantics
                     // below change, on the node tree.search(key) finds
  };
  Kind kind = Kind::kFree;
  octomap::OcTreeKey key;
  // Depth of the node whose state changed: 16 is the voxel itself, d < 16 a pruned node standing
  // for all 8^(16 - d) voxels below it (each of them now has this state).
  uint8_t depth = 16;
  float log_odds = 0;  // kFree, kOccupied: the voxel's new occupancy log-odds
  // kOccupied, kSemantics: the node's semantic state after the update.
  uint8_t label = 0;  // class id + 1, 0 = none
  uint16_t visits = 0;
  float confidence = 0;
  bool has_topk = false;  // Bayesian fusion wrote the node's top-k
  TopK topk;
};

// Applies a frame's changes, in order, to `tree` (which must be in the state the frame started
// from). Throws Error naming the entry when one cannot apply (a kSemantics entry on no node).
void ApplyChanges(SemanticOcTree& tree, const std::vector<NodeChange>& changes);

}  // namespace semexp::map
