#include "pipeline/metrics/voxel_counts.h"

#include <gtest/gtest.h>

namespace semexp::metrics {
namespace {

world::Aabb Box(double lo, double hi) {
  world::Aabb b;
  b.min = Eigen::Vector3d::Constant(lo);
  b.max = Eigen::Vector3d::Constant(hi);
  return b;
}

TEST(VoxelCounts, HandBuiltMap) {
  map::SemanticOcTree tree(1.0);
  // A 2x2x2 block of free voxels (prunes into one leaf), 2 occupied voxels, one outside the box.
  for (int x = 0; x < 2; ++x) {
    for (int y = 0; y < 2; ++y) {
      for (int z = 0; z < 2; ++z) {
        for (int k = 0; k < 10; ++k) tree.updateNode(octomap::point3d(x + 0.5F, y + 0.5F, z + 0.5F), false);
      }
    }
  }
  auto* labelled = tree.updateNode(octomap::point3d(3.5F, 3.5F, 3.5F), true);
  labelled->label = 5;
  labelled->confidence = 0.9F;
  auto* low = tree.updateNode(octomap::point3d(2.5F, 3.5F, 3.5F), true);
  low->label = 5;
  low->confidence = 0.4F;
  tree.updateNode(octomap::point3d(3.5F, 2.5F, 3.5F), true);  // occupied, unlabelled
  tree.updateNode(octomap::point3d(9.5F, 9.5F, 9.5F), true);  // outside the box
  tree.prune();
  // Centres 0.5 .. 3.5 per axis lie in [0, 4]: 64 voxels.
  const VoxelCounts c = CountVoxels(tree, Box(0, 4), 0.7);
  EXPECT_EQ(c.total(), 64U);
  EXPECT_EQ(c.free, 8U);
  EXPECT_EQ(c.occupied_high_confidence, 1U);
  EXPECT_EQ(c.occupied_low_confidence, 1U);
  EXPECT_EQ(c.occupied_unlabelled, 1U);
  EXPECT_EQ(c.unknown, 64U - 11U);
  EXPECT_DOUBLE_EQ(c.coverage(), 11.0 / 64.0);
  // A box that cuts the pruned block in half counts half of it.
  world::Aabb half = Box(0, 4);
  half.max.x() = 1.0;  // centres 0.5 only
  EXPECT_EQ(CountVoxels(tree, half).free, 4U);
}

TEST(VoxelCounts, EmptyTreeIsAllUnknown) {
  map::SemanticOcTree tree(0.5);
  const VoxelCounts c = CountVoxels(tree, Box(-1, 1));
  EXPECT_EQ(c.unknown, 64U);  // centres -0.75 .. 0.75
  EXPECT_EQ(c.coverage(), 0.0);
}

}  // namespace
}  // namespace semexp::metrics
