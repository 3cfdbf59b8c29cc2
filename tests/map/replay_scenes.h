// Frames for the map-change tests (map_change_test.cc, map_log_test.cc) and the comparison of two
// trees node for node.
#pragma once

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "pipeline/core/fs.h"
#include "pipeline/map/integrator.h"
#include "pipeline/map/map_change.h"
#include "pipeline/io/map_io.h"
#include "tests/support/temp_dir.h"

namespace semexp::map::replay_test {

inline cloud::AnnotatedPoint Point(float x, float y, float z, uint32_t label = 0, float conf = 0,
                                   uint32_t alt = 0, float alt_conf = 0) {
  cloud::AnnotatedPoint p;
  p.p_W = {x, y, z};
  p.label = label;
  p.confidence = conf;
  p.label_alt = {alt, 0};
  p.confidence_alt = {alt_conf, 0};
  return p;
}

inline cloud::AnnotatedCloud Cloud(const Eigen::Vector3d& origin,
                                   std::vector<cloud::AnnotatedPoint> pts) {
  cloud::AnnotatedCloud c;
  c.T_W_C.translation() = origin;
  c.has_topk = true;
  c.points = std::move(pts);
  return c;
}

// The block scene, at 0.5 m: a 2x2x2 block of voxels B = [2, 3)^3 (one depth-15 node) whose 8th
// voxel (2.75, 2.75, 2.75) is observed apart from its 7 siblings, so that the block prunes while
// occupied, early-aborts as one pruned node, is expanded again by a ray through the 8th voxel
// (its children then share the pruned node's top-k pool entry), and one sibling is fused alone.
// Background frames from (0.25, 0.25, 0.25) carve free space towards a labelled wall at x = -3.8
// (it prunes, then clamps and early-aborts); they never reach B.
constexpr double kBlockResolution = 0.5;
inline const octomap::point3d kEighth(2.75F, 2.75F, 2.75F);
inline const octomap::point3d kFirstSibling(2.25F, 2.25F, 2.25F);

inline std::vector<cloud::AnnotatedPoint> Background() {
  std::vector<cloud::AnnotatedPoint> pts;
  for (int iy = 0; iy < 40; ++iy) {
    for (int iz = 0; iz < 40; ++iz) {
      const auto label = static_cast<uint32_t>(1 + (iy / 5 + iz / 5) % 3);
      pts.push_back(
          Point(-3.8F, -1.95F + 0.1F * iy, -1.95F + 0.1F * iz, label, 0.7F, 1 + label % 3, 0.2F));
    }
  }
  return pts;
}

inline std::vector<cloud::AnnotatedCloud> BlockFrames() {
  const Eigen::Vector3d o1(0.25, 0.25, 0.25);  // sees the 7 siblings and the wall
  const Eigen::Vector3d o2(2.75, 2.75, 4.75);  // straight down onto the 8th voxel only
  const Eigen::Vector3d o3(3.25, 2.6, 2.75);   // a ray through the 8th voxel, ending outside B
  const auto eighth_hit = Point(2.75F, 2.75F, 2.75F);
  const auto through_eighth = Point(2.6F, 3.25F, 2.75F);
  std::vector<cloud::AnnotatedPoint> siblings = Background();
  for (int i = 0; i < 7; ++i) {  // (i & 1, i & 2, i & 4) != (1, 1, 1): unlabelled surfaces
    siblings.push_back(Point(2.25F + 0.5F * static_cast<float>(i & 1),
                             2.25F + 0.5F * static_cast<float>((i >> 1) & 1),
                             2.25F + 0.5F * static_cast<float>((i >> 2) & 1)));
  }
  std::vector<cloud::AnnotatedCloud> frames;
  // 0-4: 5 hits clamp the siblings (visits 5).
  for (int f = 0; f < 5; ++f) frames.push_back(Cloud(o1, siblings));
  // 5-7 hit, 8-9 miss, 10-12 hit the 8th voxel: its 6th hit clamps it with visits 5 before the
  // increment, equal to its siblings: the update prunes B and returns the depth-15 node.
  for (int f = 5; f < 8; ++f) frames.push_back(Cloud(o2, {eighth_hit}));
  for (int f = 8; f < 10; ++f) frames.push_back(Cloud(o3, {through_eighth}));
  for (int f = 10; f < 13; ++f) frames.push_back(Cloud(o2, {eighth_hit}));
  // 13: a labelled hit early-aborts on the pruned block (semantics of the depth-15 node).
  frames.push_back(Cloud(o2, {Point(2.75F, 2.75F, 2.75F, 2, 0.9F, 3, 0.05F)}));
  // 14: a miss expands the block again (the 8 copies share its top-k).
  frames.push_back(Cloud(o3, {through_eighth}));
  // 15: one sibling fused alone, clamped: early abort on a voxel whose top-k is shared.
  std::vector<cloud::AnnotatedPoint> one = Background();
  one.push_back(Point(2.25F, 2.25F, 2.25F, 3, 0.6F, 2, 0.3F));
  frames.push_back(Cloud(o1, one));
  // 16-18: free space clamped (free early aborts), the wall keeps fusing.
  for (int f = 16; f < 19; ++f) frames.push_back(Cloud(o1, Background()));
  return frames;
}

// Random surfaces around moving origins at 0.15 m (as the integrator's thread test).
inline std::vector<cloud::AnnotatedCloud> RandomFrames(int count) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-5.5F, 5.5F);
  std::vector<cloud::AnnotatedCloud> frames;
  for (int frame = 0; frame < count; ++frame) {
    std::vector<cloud::AnnotatedPoint> pts;
    for (int i = 0; i < 3000; ++i) {
      pts.push_back(Point(u(rng), u(rng), 0.5F * u(rng), 1 + i % 4, 0.3F + 0.1F * (i % 6),
                          1 + (i + 1) % 4, 0.1F));
    }
    // A floor seen every frame: it clamps and early-aborts.
    for (int i = 0; i < 2000; ++i) {
      pts.push_back(
          Point(-2.0F + 0.1F * (i % 40), -2.0F + 0.1F * (i / 40), -0.9F, 5, 0.8F, 6, 0.1F));
    }
    frames.push_back(Cloud(Eigen::Vector3d(0.2 * (frame % 3), -0.1 * (frame % 2), 1.0), pts));
  }
  return frames;
}

inline std::string Slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The tree's map.ot bytes (map_io).
inline std::string OtBytes(const SemanticOcTree& tree) {
  semexp::testing::TempDir dir;
  io::WriteSemanticTree(tree, dir / "map.ot");
  return Slurp(dir / "map.ot");
}

// Every node (inner nodes included, in iteration order) equal in key, depth, log-odds and
// semantics, top-k pool index and entry included; the .ot bytes equal; the same pool size.
inline void ExpectSameTree(const SemanticOcTree& expected, const SemanticOcTree& got,
                           const std::string& where) {
  ASSERT_EQ(OtBytes(got), OtBytes(expected)) << where;
  ASSERT_EQ(got.size(), expected.size()) << where;
  ASSERT_EQ(got.getNumLeafNodes(), expected.getNumLeafNodes()) << where;
  ASSERT_EQ(got.topk_pool_size(), expected.topk_pool_size()) << where;
  auto a = expected.begin_tree();
  auto b = got.begin_tree();
  size_t nodes = 0;
  for (; a != expected.end_tree() && b != got.end_tree(); ++a, ++b, ++nodes) {
    ASSERT_EQ(b.getKey(), a.getKey()) << where << " node " << nodes;
    ASSERT_EQ(b.getDepth(), a.getDepth()) << where << " node " << nodes;
    ASSERT_EQ(b.isLeaf(), a.isLeaf()) << where << " node " << nodes;
    ASSERT_EQ(b->getLogOdds(), a->getLogOdds()) << where << " node " << nodes;
    ASSERT_EQ(b->label, a->label) << where << " node " << nodes;
    ASSERT_EQ(b->visits, a->visits) << where << " node " << nodes;
    ASSERT_EQ(b->confidence, a->confidence) << where << " node " << nodes;
    ASSERT_EQ(b->topk, a->topk) << where << " node " << nodes;
    const TopK* ta = expected.FindTopK(*a);
    const TopK* tb = got.FindTopK(*b);
    ASSERT_EQ(tb != nullptr, ta != nullptr) << where << " node " << nodes;
    if (ta != nullptr) {
      ASSERT_EQ(*tb, *ta) << where << " node " << nodes;
    }
  }
  ASSERT_TRUE(a == expected.end_tree() && b == got.end_tree()) << where;
  ASSERT_EQ(nodes, expected.size()) << where;
}

inline IntegratorOptions Options(Fusion fusion, double resolution) {
  IntegratorOptions options;
  options.resolution = resolution;
  options.fusion = fusion;
  options.num_classes = 10;
  return options;
}

}  // namespace semexp::map::replay_test
