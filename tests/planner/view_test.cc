// The view model, the exploration box in keys, and the dense copy of the map.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "pipeline/core/error.h"
#include "pipeline/planner/dense_map.h"
#include "tests/planner/test_maps.h"

namespace semexp::planner {
namespace {

using test::Box;
using test::Centre;
using test::kRes;
using test::Put;

TEST(Frustum, SidePlanesRangeAndYaw) {
  const ViewModel model;  // 60° x 45°, 5 m
  const Frustum ahead(model, View{Eigen::Vector3d::Zero(), 0});
  EXPECT_TRUE(ahead.Contains({1, 0, 0}));
  EXPECT_TRUE(ahead.Contains({5, 0, 0}));  // range inclusive
  EXPECT_FALSE(ahead.Contains({5.01, 0, 0}));
  EXPECT_FALSE(ahead.Contains({0, 0, 0}));  // the view point itself: no direction
  EXPECT_FALSE(ahead.Contains({-1, 0, 0}));
  const double t30 = std::tan(std::numbers::pi / 6);
  const double t22 = std::tan(std::numbers::pi / 8);
  EXPECT_TRUE(ahead.Contains({1, 0.99 * t30, 0}));
  EXPECT_FALSE(ahead.Contains({1, 1.01 * t30, 0}));
  EXPECT_TRUE(ahead.Contains({1, -0.99 * t30, 0.99 * t22}));
  EXPECT_FALSE(ahead.Contains({1, 0, -1.01 * t22}));
  // yaw = 90°: the camera looks along +y, its left is -x.
  const Frustum left(model, View{Eigen::Vector3d::Zero(), std::numbers::pi / 2});
  EXPECT_TRUE(left.Contains({0, 1, 0}));
  EXPECT_FALSE(left.Contains({1, 0, 0}));
  EXPECT_TRUE(left.Contains({-0.99 * t30, 1, 0}));
  EXPECT_FALSE(left.Contains({1.01 * t30, 1, 0}));
}

TEST(ViewModel, CheckNamesTheOption) {
  ViewModel model;
  EXPECT_NO_THROW(model.Check());
  model.hfov_deg = 180;
  try {
    model.Check();
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_EQ(e.field(), "--hfov-view");
  }
  model = ViewModel{};
  model.range = 0;
  EXPECT_THROW(model.Check(), UsageError);
}

TEST(BoundsKeys, VoxelsWhoseCentresAreInside) {
  const map::SemanticOcTree tree(kRes);
  // x [0, 1]: centres 0.25, 0.75; x [0.3, 1.0]: only 0.75; [0.3, 0.7]: none.
  KeyBox box = BoundsKeys(tree, Box({0, 0, 0}, {1, 1, 1}));
  ASSERT_FALSE(box.empty);
  EXPECT_EQ(box.min[0], 32768);
  EXPECT_EQ(box.max[0], 32769);
  box = BoundsKeys(tree, Box({0.3, 0, 0}, {1, 1, 1}));
  EXPECT_EQ(box.min[0], 32769);
  EXPECT_EQ(box.max[0], 32769);
  EXPECT_TRUE(BoundsKeys(tree, Box({0.3, 0, 0}, {0.7, 1, 1})).empty);
  // Faces through centres count as inside; negative coordinates.
  box = BoundsKeys(tree, Box({-0.75, 0.25, 0}, {-0.25, 0.25, 1}));
  EXPECT_EQ(box.min[0], 32766);
  EXPECT_EQ(box.max[0], 32767);
  EXPECT_EQ(box.min[1], 32768);
  EXPECT_EQ(box.max[1], 32768);
  const KeyBox grown = Grow(box, 1);
  EXPECT_EQ(grown.min[0], 32765);
  EXPECT_EQ(grown.max[1], 32769);
  EXPECT_THROW(BoundsKeys(tree, Box({-1e9, 0, 0}, {1, 1, 1})), Error);
}

TEST(DenseMap, CopiesVoxelsAndExpandsPrunedLeaves) {
  map::SemanticOcTree tree(kRes);
  // Eight equal voxels [0, 1)³ prune to one leaf of depth 15; one more voxel stays apart.
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) {
      for (int k = 0; k < 2; ++k) Put(tree, Centre(i, j, k), 0.7, 5, 0.4F, 2);
    }
  }
  Put(tree, Centre(2, 0, 0), 0.3);
  tree.updateInnerOccupancy();
  tree.prune();
  ASSERT_EQ(tree.getNumLeafNodes(), 2U);

  // A box cutting the pruned leaf: x in [0.5, 1.5), y, z in [0, 0.5).
  const KeyBox box = BoundsKeys(tree, Box({0.5, 0, 0}, {1.5, 0.5, 0.5}));
  const DenseMap dense(tree, box);
  ASSERT_EQ(dense.num_cells(), 2U);
  const DenseMap::Cell& in_leaf = dense.at(tree.coordToKey(0.75, 0.25, 0.25));
  EXPECT_EQ(in_leaf.state, VoxelState::kOccupied);
  EXPECT_NEAR(in_leaf.p_occ, 0.7, 1e-6);
  EXPECT_EQ(in_leaf.label, 5);
  EXPECT_FLOAT_EQ(in_leaf.confidence, 0.4F);
  EXPECT_EQ(in_leaf.visits, 2);
  const DenseMap::Cell& free = dense.at(tree.coordToKey(1.25, 0.25, 0.25));
  EXPECT_EQ(free.state, VoxelState::kFree);
  EXPECT_EQ(dense.KeyOf(1), tree.coordToKey(1.25, 0.25, 0.25));

  // Unknown where the tree has no node.
  const DenseMap wide(tree, BoundsKeys(tree, Box({0, 0, 0}, {3, 1, 1})));
  ASSERT_EQ(wide.num_cells(), 6U * 2 * 2);
  EXPECT_EQ(wide.at(tree.coordToKey(2.75, 0.25, 0.25)).state, VoxelState::kUnknown);
  EXPECT_EQ(wide.at(tree.coordToKey(0.25, 0.75, 0.75)).state, VoxelState::kOccupied);
  for (size_t i = 0; i < wide.num_cells(); ++i) EXPECT_EQ(wide.Index(wide.KeyOf(i)), i);
}

TEST(RaycastEvaluator, RejectsASpacingThatCanMissVoxels) {
  const map::SemanticOcTree tree(kRes);
  try {
    RaycastEvaluator(tree, Box({0, 0, 0}, {1, 1, 1}), ViewModel{}, RaycastOptions{0.8, 1});
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_EQ(e.field(), "--ray-spacing");
  }
  EXPECT_THROW(RaycastOptions({0.6, 0}).Check(), UsageError);
}

}  // namespace
}  // namespace semexp::planner
