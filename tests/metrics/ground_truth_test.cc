#include "pipeline/metrics/ground_truth.h"

#include <gtest/gtest.h>

#include "tests/metrics/test_world.h"

namespace semexp::metrics {
namespace {

using testing::AddBox;
using testing::EmptyWorld;

// Index of the grid voxel whose centre is `c`.
uint64_t IndexOf(const VoxelGrid& grid, const Eigen::Vector3d& c) {
  for (uint64_t i = 0; i < grid.size(); ++i) {
    if ((grid.Centre(i) - c).norm() < 1e-9) return i;
  }
  ADD_FAILURE() << "no voxel at " << c.transpose();
  return 0;
}

TEST(VoxelGrid, CentresInTheBox) {
  world::Aabb box;
  box.min = Eigen::Vector3d(0, 0, 0);
  box.max = Eigen::Vector3d(4, 2, 1);
  const VoxelGrid grid = VoxelGrid::Of(box, 1.0);
  EXPECT_EQ(grid.size(), 4U * 2U * 1U);
  EXPECT_EQ(grid.Centre(0), Eigen::Vector3d(0.5, 0.5, 0.5));
  EXPECT_EQ(grid.Centre(grid.size() - 1), Eigen::Vector3d(3.5, 1.5, 0.5));
  EXPECT_EQ(grid.Key(0, 0), 32768);
}

TEST(GroundTruth, SurfaceVoxelsOfA2x1x1BoxAtResolution1) {
  world::World w = EmptyWorld(-2, 4);
  // Faces 0.2 m inside voxel boundaries: voxels x 0..2, y 0..1, z 0..1 cut the surface, none lies
  // wholly inside (the box is 1 m thick), none outside is within the 1 mm slack.
  AddBox(w, "table", 5, {0.2, 0.2, 0.2}, {2.2, 1.2, 1.2});
  const GroundTruth gt = BuildGroundTruth(w, 1.0);
  EXPECT_EQ(gt.object_surface_voxels[0], 3U * 2U * 2U);
  EXPECT_EQ(gt.SurfaceObjects(IndexOf(gt.grid, {2.5, 1.5, 1.5})), std::vector<uint32_t>{0});
  EXPECT_TRUE(gt.SurfaceObjects(IndexOf(gt.grid, {3.5, 0.5, 0.5})).empty());
}

TEST(GroundTruth, SurfaceVoxelsOfA2x1x1BoxAtResolution05) {
  world::World w = EmptyWorld(-2, 4);
  // [0.1, 2.1] x [0.1, 1.1]^2 touches 5 x 3 x 3 voxels; 3 x 1 x 1 of them lie wholly inside.
  AddBox(w, "table", 5, {0.1, 0.1, 0.1}, {2.1, 1.1, 1.1});
  const GroundTruth gt = BuildGroundTruth(w, 0.5);
  EXPECT_EQ(gt.object_surface_voxels[0], 45U - 3U);
  EXPECT_TRUE(gt.SurfaceObjects(IndexOf(gt.grid, {0.75, 0.75, 0.75})).empty());  // inside
  EXPECT_EQ(gt.SurfaceObjects(IndexOf(gt.grid, {0.25, 0.75, 0.75})).size(), 1U);
}

TEST(GroundTruth, FaceOnAVoxelBoundaryCountsBothSides) {
  world::World w = EmptyWorld(-2, 4);
  // [0, 1]^3 exactly one voxel: with the slack, it and its 26 neighbours are surface voxels.
  AddBox(w, "box", 1, {0, 0, 0}, {1, 1, 1});
  const GroundTruth gt = BuildGroundTruth(w, 1.0);
  EXPECT_EQ(gt.object_surface_voxels[0], 27U);
}

TEST(GroundTruth, ObservableMaskExcludesTheBoxInterior) {
  world::World w = EmptyWorld(0, 4);  // 64 voxels
  // Centres 0.5 .. 3.5 lie inside; those with all 6 neighbours inside: 1.5 .. 2.5, 8 voxels.
  AddBox(w, "block", 2, {0.2, 0.2, 0.2}, {3.8, 3.8, 3.8});
  const GroundTruth gt = BuildGroundTruth(w, 1.0);
  ASSERT_EQ(gt.grid.size(), 64U);
  EXPECT_EQ(gt.observable_count, 56U);
  EXPECT_EQ(gt.observable[IndexOf(gt.grid, {1.5, 2.5, 1.5})], 0);
  EXPECT_EQ(gt.observable[IndexOf(gt.grid, {0.5, 1.5, 1.5})], 1);
  // The same 8 lie wholly inside, so they are not surface voxels either.
  EXPECT_EQ(gt.object_surface_voxels[0], 56U);
}

TEST(GroundTruth, EmptyWorldIsAllObservable) {
  const GroundTruth gt = BuildGroundTruth(EmptyWorld(0, 2), 0.5);
  EXPECT_EQ(gt.grid.size(), 64U);
  EXPECT_EQ(gt.observable_count, 64U);
  EXPECT_TRUE(gt.surface_objects.empty());
}

}  // namespace
}  // namespace semexp::metrics
