// The integrator's change list: SemanticOcTree's depth search and update, and ApplyChanges
// rebuilding the integrator's tree node for node.
#include "pipeline/map/map_change.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <random>
#include <string>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/map/integrator.h"
#include "tests/map/replay_scenes.h"

namespace semexp::map {
namespace {

using namespace replay_test;

void Configure(SemanticOcTree& tree, const IntegratorOptions& o) {
  tree.setProbHit(o.prob_hit);
  tree.setProbMiss(o.prob_miss);
  tree.setClampingThresMin(o.clamp_min);
  tree.setClampingThresMax(o.clamp_max);
  tree.setOccupancyThres(o.occupancy_threshold);
}

TEST(SemanticOcTree, SearchWithDepthFindsWhatSearchFinds) {
  const IntegratorOptions options = Options(Fusion::kMax, 0.15);
  SemanticOcTree tree(options.resolution);
  Integrator integrator(tree, options);
  for (const auto& frame : RandomFrames(3)) integrator.Integrate(frame, nullptr);
  std::mt19937 rng(1);
  std::uniform_int_distribution<int> offset(-45, 45);
  octomap::OcTreeKey centre;
  ASSERT_TRUE(tree.coordToKeyChecked(octomap::point3d(0, 0, 0), centre));
  std::array<size_t, 17> found_at{};
  size_t missing = 0;
  for (int i = 0; i < 100000; ++i) {
    octomap::OcTreeKey key;
    for (unsigned a = 0; a < 3; ++a)
      key[a] = static_cast<octomap::key_type>(centre[a] + offset(rng));
    unsigned depth = 99;
    const SemanticOcTreeNode* node = tree.SearchWithDepth(key, depth);
    ASSERT_EQ(node, tree.search(key));
    if (node == nullptr) {
      ++missing;
      continue;
    }
    // The node found is the one at that depth on the key's path, and a leaf.
    ASSERT_EQ(tree.search(key, depth), node);
    ASSERT_FALSE(tree.nodeHasChildren(node));
    ++found_at[depth];
  }
  EXPECT_GT(missing, 0U);
  EXPECT_GT(found_at[16], 1000U);
  EXPECT_GT(found_at[15] + found_at[14], 100U);  // pruned free space
  SemanticOcTree empty(0.15);
  unsigned depth = 99;
  EXPECT_EQ(empty.SearchWithDepth(centre, depth), nullptr);
}

// UpdateOccupancy against updateNode on twin trees, updates at random in a 4x4x4 block of keys
// (one depth-14 node) in phases of mostly or only free or occupied updates, so that voxels clamp,
// early-abort and prune up to depth 14.
TEST(SemanticOcTree, UpdateOccupancyIsUpdateNode) {
  SemanticOcTree stock(0.1);
  SemanticOcTree ours(0.1);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> coord(0, 3);
  std::uniform_real_distribution<double> u(0, 1);
  std::array<std::array<size_t, 17>, 2> returned_at{};  // [occupied][depth] of descending updates
  std::array<size_t, 2> aborted{};
  for (int step = 0; step < 40000; ++step) {
    constexpr std::array<double, 5> kOccupiedShare = {0.05, 0.95, 0.0, 1.0, 0.5};
    const bool occupied = u(rng) < kOccupiedShare[static_cast<size_t>(step / 2000) % 5];
    octomap::OcTreeKey key;
    for (unsigned a = 0; a < 3; ++a) key[a] = static_cast<octomap::key_type>(32768 + coord(rng));
    const SemanticOcTreeNode* before = stock.search(key);
    const bool clamped =
        before != nullptr && (occupied ? before->getLogOdds() >= stock.getClampingThresMaxLog()
                                       : before->getLogOdds() <= stock.getClampingThresMinLog());
    const SemanticOcTreeNode* expected = stock.updateNode(key, occupied);
    const SemanticOcTree::Update got = ours.UpdateOccupancy(key, occupied);
    ASSERT_NE(got.node, nullptr);
    ASSERT_EQ(got.changed, !clamped) << step;
    ASSERT_EQ(got.node->getLogOdds(), expected->getLogOdds()) << step;
    // The node returned holds the key, at the depth reported.
    unsigned depth = 0;
    ASSERT_EQ(ours.SearchWithDepth(key, depth), got.node) << step;
    ASSERT_EQ(got.depth, depth) << step;
    if (got.changed) {
      ++returned_at[occupied][got.depth];
    } else {
      ++aborted[occupied];
    }
    if (step % 5000 == 4999) {
      ASSERT_EQ(OtBytes(ours), OtBytes(stock)) << step;
    }
  }
  for (int occupied = 0; occupied < 2; ++occupied) {
    SCOPED_TRACE(occupied ? "occupied" : "free");
    EXPECT_GT(aborted[occupied], 1000U);
    EXPECT_GT(returned_at[occupied][16], 1000U);
    EXPECT_GT(returned_at[occupied][15], 10U);
    EXPECT_GT(returned_at[occupied][14], 0U);
  }
}

// Replays each frame's changes into a second tree, one entry at a time: each entry's depth is the
// depth of the node holding its key after it applied, and the trees are equal after every frame.
// Returns the changes per frame.
std::vector<std::vector<NodeChange>> ExpectReplayEqual(
    const IntegratorOptions& options, const std::vector<cloud::AnnotatedCloud>& frames) {
  SemanticOcTree fused(options.resolution);
  Integrator integrator(fused, options);
  SemanticOcTree replayed(options.resolution);
  Configure(replayed, options);
  std::vector<std::vector<NodeChange>> all;
  for (size_t f = 0; f < frames.size(); ++f) {
    std::vector<NodeChange> changes;
    integrator.Integrate(frames[f], nullptr, &changes);
    for (size_t i = 0; i < changes.size(); ++i) {
      const NodeChange& change = changes[i];
      ApplyChanges(replayed, {change});
      unsigned depth = 0;
      const SemanticOcTreeNode* node = replayed.SearchWithDepth(change.key, depth);
      EXPECT_NE(node, nullptr);
      if (node == nullptr) return all;
      EXPECT_EQ(depth, change.depth) << "frame " << f << " change " << i;
      if (change.kind != NodeChange::Kind::kSemantics) {
        EXPECT_EQ(node->getLogOdds(), change.log_odds) << "frame " << f << " change " << i;
      }
      if (change.kind != NodeChange::Kind::kFree) {
        EXPECT_EQ(node->label, change.label);
        EXPECT_EQ(node->visits, change.visits);
        EXPECT_EQ(node->confidence, change.confidence);
        const TopK* topk = replayed.FindTopK(*node);
        EXPECT_EQ(change.has_topk, options.fusion == Fusion::kBayes && change.label != 0);
        if (change.has_topk) {
          EXPECT_NE(topk, nullptr);
          if (topk != nullptr) {
            EXPECT_EQ(*topk, change.topk);
          }
        }
      }
    }
    ExpectSameTree(fused, replayed, "frame " + std::to_string(f));
    if (::testing::Test::HasFailure()) return all;
    all.push_back(std::move(changes));
  }
  return all;
}

size_t Count(const std::vector<NodeChange>& changes, NodeChange::Kind kind, int depth = -1) {
  return static_cast<size_t>(std::count_if(changes.begin(), changes.end(), [&](const auto& c) {
    return c.kind == kind && (depth < 0 || c.depth == depth);
  }));
}

const NodeChange* Find(const std::vector<NodeChange>& changes, const SemanticOcTree& tree,
                       const octomap::point3d& p) {
  const octomap::OcTreeKey key = tree.coordToKey(p);
  for (const auto& c : changes) {
    if (c.key == key) return &c;
  }
  return nullptr;
}

class Replay : public ::testing::TestWithParam<Fusion> {};

TEST_P(Replay, BlockSceneNodeForNode) {
  const IntegratorOptions options = Options(GetParam(), kBlockResolution);
  const auto frames = BlockFrames();
  const auto changes = ExpectReplayEqual(options, frames);
  ASSERT_EQ(changes.size(), frames.size());
  const SemanticOcTree keys(kBlockResolution);
  using Kind = NodeChange::Kind;
  // Free space near the sensor prunes while it is carved (frames 0-4).
  size_t pruned_free = 0;
  for (int f = 0; f < 5; ++f)
    pruned_free += Count(changes[f], Kind::kFree) - Count(changes[f], Kind::kFree, 16);
  EXPECT_GT(pruned_free, 10U);
  // The 8th voxel's 6th hit prunes the block: the update returns the depth-15 node.
  const NodeChange* c = Find(changes[12], keys, kEighth);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->kind, Kind::kOccupied);
  EXPECT_EQ(c->depth, 15);
  EXPECT_EQ(c->visits, 6);
  EXPECT_EQ(c->log_odds, octomap::logodds(options.clamp_max));
  // A labelled hit early-aborts on the pruned block.
  c = Find(changes[13], keys, kEighth);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->kind, Kind::kSemantics);
  EXPECT_EQ(c->depth, 15);
  EXPECT_EQ(c->visits, 7);
  EXPECT_EQ(c->label, 2);
  // A ray through the 8th voxel expands the block again.
  c = Find(changes[14], keys, kEighth);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->kind, Kind::kFree);
  EXPECT_EQ(c->depth, 16);
  EXPECT_FLOAT_EQ(c->log_odds,
                  octomap::logodds(options.clamp_max) + octomap::logodds(options.prob_miss));
  // A clamped sibling fused alone.
  c = Find(changes[15], keys, kFirstSibling);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->kind, Kind::kSemantics);
  EXPECT_EQ(c->depth, 16);
  EXPECT_EQ(c->visits, 8);
  // Frames 16-18 repeat frame 15's background: free space and the wall are clamped, so only the
  // wall's semantics change, once per wall voxel.
  for (int f = 16; f < 19; ++f) {
    EXPECT_EQ(Count(changes[f], Kind::kFree), 0U) << f;
    EXPECT_EQ(Count(changes[f], Kind::kOccupied), 0U) << f;
    EXPECT_EQ(Count(changes[f], Kind::kSemantics), Count(changes[15], Kind::kSemantics) - 1) << f;
    EXPECT_GT(Count(changes[f], Kind::kSemantics), 50U) << f;
  }
}

// Expanding a pruned node copies its top-k pool index into the 8 children, so fusing one of them
// rewrites the entry the others read: after frame 15 the unobserved 8th voxel reads the fused
// sibling's distribution. Existing behaviour, which replay reproduces (BlockSceneNodeForNode).
TEST(TopKSharing, ExpandedChildrenShareTheirPrunedNodesEntry) {
  const IntegratorOptions options = Options(Fusion::kBayes, kBlockResolution);
  const auto frames = BlockFrames();
  SemanticOcTree tree(options.resolution);
  Integrator integrator(tree, options);
  for (size_t f = 0; f < 15; ++f) integrator.Integrate(frames[f], nullptr);
  const SemanticOcTreeNode* eighth = tree.search(kEighth);
  const SemanticOcTreeNode* sibling = tree.search(kFirstSibling);
  ASSERT_NE(eighth, nullptr);
  ASSERT_NE(sibling, nullptr);
  ASSERT_NE(eighth, sibling);
  ASSERT_NE(eighth->topk, 0U);
  EXPECT_EQ(eighth->topk, sibling->topk);
  const TopK before = *tree.FindTopK(*eighth);
  integrator.Integrate(frames[15], nullptr);
  EXPECT_NE(*tree.FindTopK(*eighth), before);
  EXPECT_EQ(tree.FindTopK(*eighth), tree.FindTopK(*sibling));
}

TEST_P(Replay, RandomSurfacesNodeForNode) {
  const IntegratorOptions options = Options(GetParam(), 0.15);
  const auto changes = ExpectReplayEqual(options, RandomFrames(6));
  ASSERT_EQ(changes.size(), 6U);
  using Kind = NodeChange::Kind;
  size_t pruned_free = 0;
  size_t semantics = 0;
  for (const auto& frame : changes) {
    EXPECT_GT(Count(frame, Kind::kOccupied), 1000U);
    pruned_free += Count(frame, Kind::kFree) - Count(frame, Kind::kFree, 16);
    semantics += Count(frame, Kind::kSemantics);
  }
  EXPECT_GT(pruned_free, 100U);
  EXPECT_GT(semantics, 500U);  // the floor, clamped from its 5th frame on
}

TEST_P(Replay, ChangesDoNotChangeTheMap) {
  const IntegratorOptions options = Options(GetParam(), 0.15);
  SemanticOcTree with(options.resolution);
  SemanticOcTree without(options.resolution);
  Integrator a(with, options);
  Integrator b(without, options);
  std::vector<VoxelUpdate> updates_with;
  std::vector<VoxelUpdate> updates_without;
  std::vector<NodeChange> changes;
  for (const auto& frame : RandomFrames(3)) {
    a.Integrate(frame, &updates_with, &changes);
    b.Integrate(frame, &updates_without);
  }
  EXPECT_GT(changes.size(), 10000U);
  EXPECT_EQ(OtBytes(with), OtBytes(without));
  ASSERT_EQ(updates_with.size(), updates_without.size());
  for (size_t i = 0; i < updates_with.size(); ++i) {
    EXPECT_EQ(updates_with[i].key, updates_without[i].key);
    EXPECT_EQ(updates_with[i].fused_confidence, updates_without[i].fused_confidence);
  }
}

INSTANTIATE_TEST_SUITE_P(Fusion, Replay, ::testing::Values(Fusion::kMax, Fusion::kBayes),
                         [](const ::testing::TestParamInfo<Fusion>& p) {
                           return std::string(p.param == Fusion::kMax ? "Max" : "Bayes");
                         });

TEST(ApplyChanges, SemanticsOnAnUnknownKeyIsAnError) {
  SemanticOcTree tree(0.1);
  NodeChange change;
  change.kind = NodeChange::Kind::kSemantics;
  change.key = tree.coordToKey(octomap::point3d(1, 1, 1));
  change.label = 3;
  EXPECT_THROW(ApplyChanges(tree, {change}), Error);
  tree.updateNode(change.key, true);
  change.depth = 15;  // the voxel is at depth 16
  EXPECT_THROW(ApplyChanges(tree, {change}), Error);
  change.depth = 16;
  ApplyChanges(tree, {change});
  EXPECT_EQ(tree.search(change.key)->label, 3);
}

}  // namespace
}  // namespace semexp::map
