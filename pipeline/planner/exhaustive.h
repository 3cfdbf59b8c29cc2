#pragma once

#include "pipeline/map/semantic_octree.h"
#include "pipeline/planner/view.h"
#include "pipeline/world/world.h"

namespace semexp::planner {

// The reference evaluator, as nbvplanner and the paper's authors compute visibility: every voxel
// centre in the cube of side 2 x range around the view (clipped to the exploration box) that lies
// in the frustum gets its own ray of keys (OctoMap's DDA, map::TraceRay) looked up in the tree; it
// is visible unless an occupied voxel lies strictly before it. P_vis comes from that ray.
// A view outside `bounds_W` sees nothing. Slow (one tree search per key of every ray): the
// ground truth for RaycastEvaluator, not for planning.
VisibleSet VisibleExhaustive(const map::SemanticOcTree& tree, const world::Aabb& bounds_W,
                             const ViewModel& model, const View& view);

}  // namespace semexp::planner
