#pragma once

// Builders for the hand-made maps of the planner tests.
#include <cstddef>
#include <cstdint>
#include <vector>

#include <octomap/octomap_utils.h>

#include <Eigen/Core>

#include "pipeline/map/semantic_octree.h"
#include "pipeline/planner/visibility.h"
#include "pipeline/world/world.h"

namespace semexp::planner::test {

// Tiny maps use 0.5 m voxels: voxel (i, j, k) spans [0.5 i, 0.5 i + 0.5) per axis.
constexpr double kRes = 0.5;
constexpr double kRes3 = kRes * kRes * kRes;

inline Eigen::Vector3d Centre(int i, int j = 0, int k = 0) {
  return {kRes * (i + 0.5), kRes * (j + 0.5), kRes * (k + 0.5)};
}

inline world::Aabb Box(const Eigen::Vector3d& min, const Eigen::Vector3d& max) {
  world::Aabb box;
  box.min = min;
  box.max = max;
  return box;
}

// Sets the voxel at `p_W` to occupancy `p_occ` and the given semantics. Lazy: no pruning, so the
// node is the voxel itself.
inline void Put(map::SemanticOcTree& tree, const Eigen::Vector3d& p_W, double p_occ,
                uint8_t label = 0, float confidence = 0, uint16_t visits = 0) {
  const octomap::OcTreeKey key = tree.coordToKey(octomap::point3d(
      static_cast<float>(p_W.x()), static_cast<float>(p_W.y()), static_cast<float>(p_W.z())));
  map::SemanticOcTreeNode* node =
      tree.setNodeValue(key, octomap::logodds(p_occ), /*lazy_eval=*/true);
  node->label = label;
  node->confidence = confidence;
  node->visits = visits;
}

// An evaluator configuration under test.
struct EvaluatorCase {
  const char* name;
  Evaluator evaluator;
  int levels;  // raycast grids
};
inline const EvaluatorCase kEvaluatorCases[] = {
    {"exhaustive", Evaluator::kExhaustive, 1},
    {"raycast", Evaluator::kRaycast, 1},
    {"raycast_levels", Evaluator::kRaycast, 4},
};

// The visible set of `view`, from an evaluator built fresh (one planning iteration).
inline VisibleSet See(const EvaluatorCase& c, const map::SemanticOcTree& tree,
                      const world::Aabb& bounds, const ViewModel& model, const View& view) {
  RaycastOptions raycast;
  raycast.levels = c.levels;
  return Visibility(tree, bounds, model, c.evaluator, raycast).Visible(view);
}

}  // namespace semexp::planner::test
