// The dense copy of the map kept in step with the tree by its change lists: after any sequence of
// frames it equals a copy built afresh, cell for cell.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "pipeline/planner/dense_map.h"
#include "tests/planner/map_changes.h"
#include "tests/planner/synthetic_room.h"

namespace semexp::planner {
namespace {

void ExpectSameCells(const DenseMap& updated, const map::SemanticOcTree& tree, const KeyBox& box,
                     int frame) {
  const DenseMap fresh(tree, box);
  ASSERT_EQ(updated.num_cells(), fresh.num_cells());
  size_t differ = 0;
  size_t first = 0;
  for (size_t i = 0; i < fresh.num_cells(); ++i) {
    if (!(updated.at(i) == fresh.at(i))) {
      if (differ++ == 0) first = i;
    }
  }
  EXPECT_EQ(differ, 0U) << "frame " << frame << ": first at key (" << fresh.KeyOf(first)[0] << ", "
                        << fresh.KeyOf(first)[1] << ", " << fresh.KeyOf(first)[2] << ")";
}

// A box inside the room, off the key grid's coarse node borders, so that pruned nodes straddle
// its faces and many edits fall outside it.
KeyBox TestBox(const map::SemanticOcTree& tree) {
  world::Aabb b;
  b.min = Eigen::Vector3d(0.7, 1.1, 0.3);
  b.max = Eigen::Vector3d(4.4, 5.2, 1.9);
  return BoundsKeys(tree, b);
}

TEST(DenseMapUpdate, FromTheHelpersKeyBoxes) {
  const octomap::OcTreeKey k(32769, 40000, 1);
  const KeyBox voxel = NodeKeys(k, 16);
  EXPECT_EQ(voxel.min, k);
  EXPECT_EQ(voxel.max, k);
  const KeyBox node = NodeKeys(k, 13);  // 8 keys per axis
  EXPECT_EQ(node.min, octomap::OcTreeKey(32768, 40000, 0));
  EXPECT_EQ(node.max, octomap::OcTreeKey(32775, 40007, 7));
  const KeyBox root = NodeKeys(k, 0);
  EXPECT_EQ(root.min, octomap::OcTreeKey(0, 0, 0));
  EXPECT_EQ(root.max, octomap::OcTreeKey(65535, 65535, 65535));
  EXPECT_TRUE(Intersect(voxel, node).Contains(k));
  EXPECT_TRUE(Intersect(NodeKeys(octomap::OcTreeKey(0, 0, 0), 16), voxel).empty);
}

TEST(DenseMapUpdate, RandomEditsIncludingPrunedNodesAndEditsOutsideTheBox) {
  for (const uint32_t seed : {1U, 2U, 3U}) {
    map::SemanticOcTree tree = test::MakeRoom(seed);
    const KeyBox box = TestBox(tree);
    DenseMap dense(tree, box);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> x(0, 6), z(0, 2.5);
    size_t changes = 0;
    size_t pruned = 0;
    size_t outside = 0;
    for (int frame = 0; frame < 30; ++frame) {
      const Eigen::Vector3d centre(x(rng), x(rng), z(rng));
      const std::vector<map::NodeChange> frame_changes = test::RandomFrame(tree, centre, 1.0, rng);
      std::vector<KeyBox> refreshed;
      dense.Update(tree, frame_changes, &refreshed);
      for (const map::NodeChange& c : frame_changes) {
        pruned += c.depth < 16 ? 1 : 0;
        outside += Intersect(NodeKeys(c.key, c.depth), box).empty ? 1 : 0;
      }
      EXPECT_LE(refreshed.size(), frame_changes.size());
      changes += frame_changes.size();
      ExpectSameCells(dense, tree, box, frame);
    }
    // The sequences exercise what they are meant to.
    EXPECT_GT(changes, 1000U);
    EXPECT_GT(pruned, 20U);
    EXPECT_GT(outside, 100U);
  }
}

TEST(DenseMapUpdate, ScansAsTheIntegratorMakesThem) {
  map::SemanticOcTree tree(0.15);
  const KeyBox box = BoundsKeys(tree, test::RoomBounds());
  DenseMap dense(tree, box);  // empty tree: all unknown
  std::mt19937 rng(4);
  const Eigen::Vector3d poses[] = {{1.0, 1.0, 1.2}, {4.0, 3.5, 1.5}, {1.0, 3.0, 1.0},
                                   {3.5, 1.2, 0.8}, {2.0, 4.8, 1.9}, {5.2, 5.0, 1.1}};
  size_t changes = 0;
  int frame = 0;
  for (int round = 0; round < 2; ++round) {
    for (const Eigen::Vector3d& pose : poses) {
      const std::vector<map::NodeChange> frame_changes =
          test::ScanFrame(tree, pose, 45.0 * frame, rng);
      changes += frame_changes.size();
      dense.Update(tree, frame_changes);
      ExpectSameCells(dense, tree, box, frame++);
    }
  }
  EXPECT_GT(changes, 10000U);
  // Several frames at once: their changes concatenated, applied after the last frame.
  std::vector<map::NodeChange> batch;
  for (const Eigen::Vector3d& pose : poses) {
    const std::vector<map::NodeChange> c = test::ScanFrame(tree, pose, 45.0 * frame++, rng);
    batch.insert(batch.end(), c.begin(), c.end());
  }
  dense.Update(tree, batch);
  ExpectSameCells(dense, tree, box, frame);
}

TEST(DenseMapUpdate, AChangeAtTheRootRefreshesTheWholeBox) {
  map::SemanticOcTree tree = test::MakeRoom();
  const KeyBox box = TestBox(tree);
  DenseMap dense(tree, box);
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    it->label = static_cast<uint8_t>(it->label + 1);
  }
  map::NodeChange all;
  all.key = octomap::OcTreeKey(0, 0, 0);
  all.depth = 0;
  dense.Update(tree, {all});
  ExpectSameCells(dense, tree, box, 0);
}

}  // namespace
}  // namespace semexp::planner
