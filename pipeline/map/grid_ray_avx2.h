#pragma once

// The integrator's free-space marking, four rays at a time in AVX2 registers, where the CPU has
// AVX2 (TraceRaysInGrid's two SSE2 lanes elsewhere). The same voxels: each lane runs exactly
// StepGridRay's compares and additions, and the cells a ray visits are a set, so the order in
// which lanes mark them does not matter.
#include <cstddef>
#include <cstdint>

#include "pipeline/map/grid_ray.h"
#include "pipeline/map/semantic_octree.h"

namespace semexp::map {

// Whether this CPU runs MarkRaysInGridAvx2 (checked once).
bool HasAvx2();

// TraceRaysInGrid from `origin` to each of `ends[0..n)` with the visit `marks[cell] = 1`: the
// result and end key of ray i in results[i], keys[i]. `marks` must hold `spare` + 1 bytes, where
// `spare` is at least the grid's cell count: lanes with no cell to mark in a step write there,
// so the step has no branch per lane. Only where HasAvx2().
void MarkRaysInGridAvx2(const SemanticOcTree& tree, const KeyGrid& grid,
                        const octomap::point3d& origin, const octomap::OcTreeKey& key_origin,
                        const octomap::point3d* ends, size_t n, GridRay* results,
                        octomap::OcTreeKey* keys, uint8_t* marks, int64_t spare);

}  // namespace semexp::map
