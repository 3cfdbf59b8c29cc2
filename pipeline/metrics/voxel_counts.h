#pragma once

#include <cstdint>

#include "pipeline/map/semantic_octree.h"
#include "pipeline/world/world.h"

namespace semexp::metrics {

// Full-resolution voxels of a box by state (pruned leaves count every voxel they cover).
struct VoxelCounts {
  uint64_t free = 0;
  uint64_t occupied_unlabelled = 0;
  uint64_t occupied_low_confidence = 0;   // labelled, confidence < threshold
  uint64_t occupied_high_confidence = 0;  // labelled, confidence >= threshold
  uint64_t unknown = 0;

  uint64_t occupied() const {
    return occupied_unlabelled + occupied_low_confidence + occupied_high_confidence;
  }
  uint64_t known() const { return free + occupied(); }
  uint64_t total() const { return known() + unknown; }
  // (free + occupied) / all (schemas/run_db.md, iteration_metrics).
  double coverage() const { return total() == 0 ? 0.0 : static_cast<double>(known()) / total(); }
};

// Counts the voxels whose centres lie in `box_W`.
VoxelCounts CountVoxels(const map::SemanticOcTree& tree, const world::Aabb& box_W,
                        double confidence_threshold = 0.7);

}  // namespace semexp::metrics
