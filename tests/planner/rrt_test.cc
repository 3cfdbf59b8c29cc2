// The RRT's collision sweep along an edge, with and without the authors' overshoot.
#include "pipeline/planner/rrt.h"

#include <gtest/gtest.h>

#include "pipeline/core/error.h"

namespace semexp::planner {
namespace {

// A free corridor x [-0.5, 3], y and z [-0.5, 0.5] at 0.1 m, one occupied voxel [1.5, 1.6] x
// [0, 0.1] x [0, 0.1] in it.
map::SemanticOcTree CorridorWithOneObstacle() {
  map::SemanticOcTree tree(0.1);
  for (double x = -0.45; x < 3; x += 0.1) {
    for (double y = -0.45; y < 0.5; y += 0.1) {
      for (double z = -0.45; z < 0.5; z += 0.1) tree.updateNode(x, y, z, false);
    }
  }
  for (int i = 0; i < 5; ++i) tree.updateNode(1.55, 0.05, 0.05, true);
  return tree;
}

TEST(Rrt, CollisionOvershootSweepsPastTheEdgesEnd) {
  const map::SemanticOcTree tree = CorridorWithOneObstacle();
  world::Aabb bounds;
  bounds.min = Eigen::Vector3d(-1, -1, -1);
  bounds.max = Eigen::Vector3d(4, 1, 1);
  const Eigen::Vector3d from(0.05, 0.05, 0.05), to(1.05, 0.05, 0.05);
  // The 0.25 m box reaches x 1.175 at the edge's end: 0.325 m short of the obstacle.
  PlannerOptions options;
  EXPECT_TRUE(Rrt(tree, bounds, options).EdgeFree(from, to, from));
  options.collision_overshoot = 0.3;  // to x 1.475: still short
  EXPECT_TRUE(Rrt(tree, bounds, options).EdgeFree(from, to, from));
  options.collision_overshoot = 0.5;  // the authors': to x 1.675, through the obstacle
  EXPECT_FALSE(Rrt(tree, bounds, options).EdgeFree(from, to, from));
  // Flying away from the obstacle (to x 0.55, swept on to 0.05) it stays free.
  EXPECT_TRUE(Rrt(tree, bounds, options).EdgeFree(to, {0.55, 0.05, 0.05}, to));
  options.collision_overshoot = -0.1;
  EXPECT_THROW(options.Check(), UsageError);
}

}  // namespace
}  // namespace semexp::planner
