// The integrator against stock OctoMap and hand-computed aggregation.
#include "pipeline/map/integrator.h"
#include "pipeline/map/grid_ray_avx2.h"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace semexp::map {
namespace {

cloud::AnnotatedPoint Point(float x, float y, float z, uint32_t label = 0, float conf = 0) {
  cloud::AnnotatedPoint p;
  p.p_W = {x, y, z};
  p.label = label;
  p.confidence = conf;
  return p;
}

cloud::AnnotatedCloud Cloud(const Eigen::Vector3d& origin, std::vector<cloud::AnnotatedPoint> pts) {
  cloud::AnnotatedCloud c;
  c.T_W_C.translation() = origin;
  c.points = std::move(pts);
  return c;
}

// Stock OctoMap with the same parameters.
octomap::OcTree StockTree(const IntegratorOptions& o) {
  octomap::OcTree tree(o.resolution);
  tree.setProbHit(o.prob_hit);
  tree.setProbMiss(o.prob_miss);
  tree.setClampingThresMin(o.clamp_min);
  tree.setClampingThresMax(o.clamp_max);
  tree.setOccupancyThres(o.occupancy_threshold);
  return tree;
}

void StockInsert(octomap::OcTree& tree, const cloud::AnnotatedCloud& c, double max_range) {
  octomap::Pointcloud scan;
  for (const auto& p : c.points) scan.push_back(p.p_W.x(), p.p_W.y(), p.p_W.z());
  const Eigen::Vector3d o = c.T_W_C.translation();
  tree.insertPointCloud(scan,
                        octomap::point3d(static_cast<float>(o.x()), static_cast<float>(o.y()),
                                         static_cast<float>(o.z())),
                        max_range);
}

// Every leaf of ours equals the stock leaf at the same key and depth, and the counts agree.
void ExpectSameOccupancy(const SemanticOcTree& ours, const octomap::OcTree& stock) {
  ASSERT_EQ(ours.getNumLeafNodes(), stock.getNumLeafNodes());
  size_t compared = 0;
  for (auto it = ours.begin_leafs(), end = ours.end_leafs(); it != end; ++it) {
    const octomap::OcTreeNode* node = stock.search(it.getKey(), it.getDepth());
    ASSERT_NE(node, nullptr);
    ASSERT_EQ(node->getLogOdds(), it->getLogOdds()) << "at depth " << it.getDepth();
    ++compared;
  }
  EXPECT_GT(compared, 100U);
}

TEST(Integrator, OccupancyIdenticalToStockInsertPointCloud) {
  // Random surfaces in a room seen from several origins, some points beyond the 5 m range.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-6.0F, 6.0F);
  std::uniform_real_distribution<float> h(0.0F, 2.5F);
  IntegratorOptions options;
  SemanticOcTree ours(options.resolution);
  Integrator integrator(ours, options);
  octomap::OcTree stock = StockTree(options);
  for (int frame = 0; frame < 6; ++frame) {
    const Eigen::Vector3d origin(0.3 * frame - 0.7, 0.11 * frame, 1.0 + 0.05 * frame);
    std::vector<cloud::AnnotatedPoint> pts;
    for (int i = 0; i < 4000; ++i) pts.push_back(Point(u(rng), u(rng), h(rng), 1 + i % 3, 0.5F));
    for (int i = 0; i < 200; ++i) pts.push_back(Point(3.0F, 0.01F * i, 1.0F));  // a wall
    const auto c = Cloud(origin, pts);
    integrator.Integrate(c, nullptr);
    StockInsert(stock, c, options.max_range);
  }
  ExpectSameOccupancy(ours, stock);
}

// A 81-cell cube of grid cells centred on `centre`, laid out as the integrator's.
KeyGrid GridAround(const octomap::OcTreeKey& centre) {
  KeyGrid grid;
  grid.side = 2 * 40 + 1;
  grid.stride[1] = grid.side;
  grid.stride[0] = static_cast<int64_t>(grid.side) * grid.side;
  for (unsigned a = 0; a < 3; ++a) grid.base[a] = centre[a] - 40;
  return grid;
}

// Rays with ends on voxel faces and corners, along axes and diagonals, and at random: the
// integrator's grid traversal must visit TraceRay's keys in TraceRay's order.
TEST(TraceRayInGrid, VisitsTraceRaysKeysInOrder) {
  SemanticOcTree tree(0.15);
  const octomap::point3d origin(0.3F, -0.45F, 1.05F);  // on voxel faces in x and z
  octomap::OcTreeKey origin_key;
  ASSERT_TRUE(tree.coordToKeyChecked(origin, origin_key));
  const KeyGrid grid = GridAround(origin_key);
  std::vector<octomap::point3d> ends;
  for (int dx = -1; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dz = -1; dz <= 1; ++dz) {
        // Axis-aligned, face and space diagonals, to voxel corners and to voxel centres.
        ends.push_back(origin + octomap::point3d(dx * 4.5F, dy * 4.5F, dz * 4.5F));
        ends.push_back(origin + octomap::point3d(dx * 3.075F, dy * 2.0F, dz * 0.15F));
      }
    }
  }
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-4.0F, 4.0F);
  for (int i = 0; i < 20000; ++i) ends.push_back(origin + octomap::point3d(u(rng), u(rng), u(rng)));
  size_t steps = 0;
  for (const octomap::point3d& end : ends) {
    std::vector<int64_t> expected;
    ASSERT_TRUE(TraceRay(tree, origin, end,
                         [&](const octomap::OcTreeKey& k) { expected.push_back(grid.Cell(k)); }));
    std::vector<int64_t> got;
    octomap::OcTreeKey key_end;
    ASSERT_EQ(TraceRayInGrid(tree, grid, origin, origin_key, end, key_end,
                             [&](int64_t cell) { got.push_back(cell); }),
              GridRay::kTraced);
    ASSERT_EQ(got, expected) << "to " << end;
    steps += got.size();
  }
  EXPECT_GT(steps, 20000U * 10);
  // An end beyond the grid's last two cells is refused, not traced.
  octomap::OcTreeKey key_end;
  EXPECT_EQ(TraceRayInGrid(tree, grid, origin, origin_key, origin + octomap::point3d(5.85F, 0, 0),
                           key_end, [](int64_t) {}),
            GridRay::kOutsideGrid);
}

// `count` rays from `origin` in random directions, up to 5 m long, every 7th inside the origin's
// voxel.
std::vector<octomap::point3d> RandomRays(const octomap::point3d& origin, unsigned seed,
                                         int count) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0F, 1.0F);
  std::uniform_real_distribution<float> len(0.0F, 5.0F);
  std::vector<octomap::point3d> ends;
  for (int i = 0; i < count; ++i) {
    const octomap::point3d dir = octomap::point3d(u(rng), u(rng), u(rng)).normalized();
    ends.push_back(origin + dir * (i % 7 == 0 ? 0.01F : len(rng)));
  }
  return ends;
}

// Rays two at a time (SSE2 lanes, refilled as rays end at different lengths): every ray's cells,
// results and end keys as TraceRay's, including rays with nothing to step and outside the tree.
TEST(TraceRaysInGrid, VisitsEveryRaysCells) {
  SemanticOcTree tree(0.15);
  const octomap::point3d origin(-1.2F, 0.75F, 0.9F);
  octomap::OcTreeKey origin_key;
  ASSERT_TRUE(tree.coordToKeyChecked(origin, origin_key));
  const KeyGrid grid = GridAround(origin_key);
  std::vector<octomap::point3d> ends = RandomRays(origin, 3, 5001);
  ends.push_back(origin + octomap::point3d(0, 0, 3.0F));  // axis-aligned
  ends.push_back(octomap::point3d(1e7F, 0, 0));           // outside the tree
  std::vector<int64_t> expected;
  for (const auto& end : ends) {
    TraceRay(tree, origin, end,
             [&](const octomap::OcTreeKey& k) { expected.push_back(grid.Cell(k)); });
  }
  std::vector<GridRay> results(ends.size());
  std::vector<octomap::OcTreeKey> keys(ends.size());
  std::vector<int64_t> got;
  TraceRaysInGrid(tree, grid, origin, origin_key, ends.data(), ends.size(), results.data(),
                  keys.data(), [&](int64_t cell) { got.push_back(cell); });
  ASSERT_GT(expected.size(), 5000U * 10);
  std::sort(expected.begin(), expected.end());
  std::sort(got.begin(), got.end());
  EXPECT_EQ(got, expected);
  for (size_t i = 0; i + 1 < ends.size(); ++i) {
    ASSERT_EQ(results[i], GridRay::kTraced) << i;
    octomap::OcTreeKey key;
    ASSERT_TRUE(tree.coordToKeyChecked(ends[i], key));
    EXPECT_EQ(keys[i], key) << i;
  }
  EXPECT_EQ(results.back(), GridRay::kOutsideTree);
}

// Four rays at a time in AVX2 lanes, set up four at a time: the same cells as TraceRay's, the same
// results and end keys as TraceRaysInGrid's, and nothing written but marks and the spare byte.
TEST(MarkRaysInGridAvx2, MarksEveryRaysCellsAndNothingElse) {
  if (!HasAvx2()) GTEST_SKIP() << "this CPU has no AVX2";
  SemanticOcTree tree(0.15);
  const octomap::point3d origin(-1.2F, 0.75F, 0.9F);
  octomap::OcTreeKey origin_key;
  ASSERT_TRUE(tree.coordToKeyChecked(origin, origin_key));
  const KeyGrid grid = GridAround(origin_key);
  std::vector<octomap::point3d> ends = RandomRays(origin, 4, 5003);
  ends.push_back(origin + octomap::point3d(0, 0, 3.0F));   // axis-aligned
  ends.push_back(origin + octomap::point3d(0, -2.5F, 0));  // axis-aligned, backwards
  ends.push_back(octomap::point3d(1e7F, 0, 0));            // outside the tree
  ends.push_back(origin + octomap::point3d(5.85F, 0, 0));  // outside the grid
  const auto cells = static_cast<int64_t>(grid.side) * grid.side * grid.side;
  std::vector<uint8_t> expected(static_cast<size_t>(cells) + 1, 0);
  std::vector<GridRay> expected_results(ends.size());
  std::vector<octomap::OcTreeKey> expected_keys(ends.size());
  TraceRaysInGrid(tree, grid, origin, origin_key, ends.data(), ends.size(),
                  expected_results.data(), expected_keys.data(),
                  [&](int64_t cell) { expected[static_cast<size_t>(cell)] = 1; });
  std::vector<uint8_t> marks(static_cast<size_t>(cells) + 1, 0);
  std::vector<GridRay> results(ends.size());
  std::vector<octomap::OcTreeKey> keys(ends.size());
  MarkRaysInGridAvx2(tree, grid, origin, origin_key, ends.data(), ends.size(), results.data(),
                     keys.data(), marks.data(), cells);
  marks.back() = 0;  // the spare
  EXPECT_GT(std::count(expected.begin(), expected.end(), 1), 5000);
  EXPECT_EQ(marks, expected);
  EXPECT_EQ(results, expected_results);
  for (size_t i = 0; i < ends.size(); ++i) {
    if (results[i] != GridRay::kOutsideTree) {
      EXPECT_EQ(keys[i], expected_keys[i]) << i;
    }
  }
  EXPECT_EQ(results[ends.size() - 2], GridRay::kOutsideTree);
  EXPECT_EQ(results.back(), GridRay::kOutsideGrid);
}

// The same frames fused with 1, 2 and 3 ray-tracing threads give identical trees and updates.
TEST(Integrator, ThreadCountDoesNotChangeTheMap) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-5.5F, 5.5F);
  std::vector<cloud::AnnotatedCloud> frames;
  for (int frame = 0; frame < 4; ++frame) {
    std::vector<cloud::AnnotatedPoint> pts;
    for (int i = 0; i < 3000; ++i) {
      pts.push_back(Point(u(rng), u(rng), 0.5F * u(rng), 1 + i % 4, 0.3F + 0.1F * (i % 6)));
    }
    frames.push_back(Cloud(Eigen::Vector3d(0.2 * frame, -0.1 * frame, 1.0), pts));
  }
  std::vector<std::vector<VoxelUpdate>> updates(3);
  std::vector<std::string> serialised(3);
  for (int threads = 1; threads <= 3; ++threads) {
    IntegratorOptions options;
    options.threads = threads;
    SemanticOcTree tree(options.resolution);
    Integrator integrator(tree, options);
    for (const auto& c : frames) integrator.Integrate(c, &updates[threads - 1]);
    std::ostringstream out;
    tree.write(out);
    serialised[threads - 1] = out.str();
  }
  ASSERT_GT(updates[0].size(), 1000U);
  for (int t = 1; t < 3; ++t) {
    EXPECT_EQ(serialised[t], serialised[0]) << t + 1 << " threads";
    ASSERT_EQ(updates[t].size(), updates[0].size());
    for (size_t i = 0; i < updates[0].size(); ++i) {
      EXPECT_EQ(updates[t][i].key, updates[0][i].key);
      EXPECT_EQ(updates[t][i].fused_label, updates[0][i].fused_label);
      EXPECT_EQ(updates[t][i].fused_confidence, updates[0][i].fused_confidence);
    }
  }
}

TEST(Integrator, OneRayFreeCellsAndEndpoint) {
  IntegratorOptions options;
  options.resolution = 0.5;
  SemanticOcTree tree(options.resolution);
  Integrator integrator(tree, options);
  // Along +x from the centre of voxel 0 to the centre of voxel 4: voxels 0..3 free, 4 occupied.
  integrator.Integrate(Cloud({0.25, 0.25, 0.25}, {Point(2.25F, 0.25F, 0.25F)}), nullptr);
  const float miss = octomap::logodds(0.4);
  const float hit = octomap::logodds(0.7);
  for (int i = 0; i < 4; ++i) {
    const auto* n = tree.search(0.25 + 0.5 * i, 0.25, 0.25);
    ASSERT_NE(n, nullptr) << i;
    EXPECT_FLOAT_EQ(n->getLogOdds(), miss);
  }
  const auto* end = tree.search(2.25, 0.25, 0.25);
  ASSERT_NE(end, nullptr);
  EXPECT_FLOAT_EQ(end->getLogOdds(), hit);
  EXPECT_EQ(tree.search(2.75, 0.25, 0.25), nullptr);
}

TEST(Integrator, CarveRangeStopsFreeSpaceButKeepsTheSurface) {
  IntegratorOptions options;
  options.resolution = 0.5;
  options.carve_range = 1.0;
  SemanticOcTree tree(options.resolution);
  Integrator integrator(tree, options);
  integrator.Integrate(Cloud({0.25, 0.25, 0.25}, {Point(3.25F, 0.25F, 0.25F, 2, 0.9F)}), nullptr);
  EXPECT_NE(tree.search(0.25, 0.25, 0.25), nullptr);
  EXPECT_NE(tree.search(0.75, 0.25, 0.25), nullptr);
  EXPECT_EQ(tree.search(1.75, 0.25, 0.25), nullptr);  // beyond the carve range: unknown
  const auto* end = tree.search(3.25, 0.25, 0.25);
  ASSERT_NE(end, nullptr);
  EXPECT_TRUE(tree.isNodeOccupied(end));
  EXPECT_EQ(end->label, 2);
}

TEST(Integrator, FarPointsCarveOnlyWhenAsked) {
  IntegratorOptions options;
  options.resolution = 0.5;
  options.max_range = 2.0;
  options.carve_range = 2.0;
  SemanticOcTree tree(options.resolution);
  Integrator integrator(tree, options);
  integrator.Integrate(Cloud({0.25, 0.25, 0.25}, {Point(4.25F, 0.25F, 0.25F)}), nullptr);
  EXPECT_NE(tree.search(1.25, 0.25, 0.25), nullptr);  // carved
  EXPECT_EQ(tree.search(4.25, 0.25, 0.25), nullptr);  // not a surface
  options.carve_far_points = false;
  SemanticOcTree ignoring(options.resolution);
  Integrator(ignoring, options)
      .Integrate(Cloud({0.25, 0.25, 0.25}, {Point(4.25F, 0.25F, 0.25F)}), nullptr);
  EXPECT_EQ(ignoring.size(), 0U);
}

TEST(Integrator, PointsOfOneFrameInOneVoxelMakeOneObservation) {
  IntegratorOptions options;
  options.resolution = 0.5;
  SemanticOcTree tree(options.resolution);
  Integrator integrator(tree, options);
  // Class 4 with 0.6 and 0.8 (sum 1.4) beats class 7 with 0.9: observation (4, 0.7).
  std::vector<VoxelUpdate> updates;
  integrator.Integrate(
      Cloud({0.25, 0.25, 0.25}, {Point(2.1F, 0.2F, 0.2F, 4, 0.6F), Point(2.3F, 0.3F, 0.3F, 4, 0.8F),
                                 Point(2.4F, 0.1F, 0.4F, 7, 0.9F)}),
      &updates);
  ASSERT_EQ(updates.size(), 1U);
  EXPECT_EQ(updates[0].observed_label, 4);
  EXPECT_FLOAT_EQ(updates[0].observed_confidence, 0.7F);
  EXPECT_EQ(updates[0].fused_label, 4);
  EXPECT_EQ(updates[0].visits, 1);
  EXPECT_NEAR(updates[0].occupancy, 0.7, 1e-6);
  // A second frame: visits count frames, not points; max fusion averages 0.7 and 0.9.
  updates.clear();
  integrator.Integrate(Cloud({0.25, 0.75, 0.25},
                             {Point(2.2F, 0.2F, 0.2F, 4, 0.9F), Point(2.2F, 0.3F, 0.2F, 4, 0.9F)}),
                       &updates);
  ASSERT_EQ(updates.size(), 1U);
  EXPECT_EQ(updates[0].visits, 2);
  EXPECT_FLOAT_EQ(updates[0].fused_confidence, 0.8F);
  const auto* node = tree.search(2.25, 0.25, 0.25);
  ASSERT_NE(node, nullptr);
  EXPECT_EQ(node->visits, 2);
  EXPECT_FLOAT_EQ(node->confidence, 0.8F);
}

// The authors' visits bug: a voxel that sees its own class again goes back to 0 visits, so they
// never reach 3; another class (or the first label) counts as a visit.
TEST(Integrator, VisitsResetWhenTheSameClassIsSeenAgain) {
  IntegratorOptions options;
  options.resolution = 0.5;
  options.visits_reset = true;
  SemanticOcTree tree(options.resolution);
  Integrator integrator(tree, options);
  const auto frame = [&](int label, float confidence) {
    integrator.Integrate(
        Cloud({0.25, 0.25, 0.25}, {Point(2.2F, 0.2F, 0.2F, label, confidence)}), nullptr);
    return tree.search(2.25, 0.25, 0.25)->visits;
  };
  EXPECT_EQ(frame(4, 0.6F), 1);  // first label
  EXPECT_EQ(frame(4, 0.6F), 0);  // the same class again
  EXPECT_EQ(frame(4, 0.6F), 0);
  EXPECT_EQ(frame(7, 0.9F), 1);  // another class (max fusion takes it, 0.9 x 0.9)
  EXPECT_EQ(frame(4, 0.5F), 2);  // class 4 again, but the voxel is class 7 now
  EXPECT_EQ(frame(7, 0.9F), 0);
  options.visits_reset = false;
  SemanticOcTree counting(options.resolution);
  Integrator plain(counting, options);
  for (int i = 0; i < 3; ++i) {
    plain.Integrate(Cloud({0.25, 0.25, 0.25}, {Point(2.2F, 0.2F, 0.2F, 4, 0.6F)}), nullptr);
  }
  EXPECT_EQ(counting.search(2.25, 0.25, 0.25)->visits, 3);
}

TEST(Integrator, BayesAggregatesTheMeanDistribution) {
  IntegratorOptions options;
  options.resolution = 0.5;
  options.fusion = Fusion::kBayes;
  options.num_classes = 10;
  options.bayes_floor = 1e-6F;
  SemanticOcTree tree(options.resolution);
  Integrator integrator(tree, options);
  auto p1 = Point(2.1F, 0.2F, 0.2F, 3, 0.6F);
  p1.label_alt = {5, 0};
  p1.confidence_alt = {0.4F, 0};
  auto p2 = Point(2.2F, 0.2F, 0.2F, 5, 0.8F);
  p2.label_alt = {3, 0};
  p2.confidence_alt = {0.2F, 0};
  auto c = Cloud({0.25, 0.25, 0.25}, {p1, p2});
  c.has_topk = true;
  std::vector<VoxelUpdate> updates;
  integrator.Integrate(c, &updates);
  // Mean: class 5 (0.4 + 0.8) / 2 = 0.6, class 3 (0.6 + 0.2) / 2 = 0.4; from a uniform prior the
  // posterior is the observation.
  ASSERT_EQ(updates.size(), 1U);
  EXPECT_EQ(updates[0].observed_label, 5);
  EXPECT_FLOAT_EQ(updates[0].observed_confidence, 0.6F);
  EXPECT_EQ(updates[0].fused_label, 5);
  EXPECT_NEAR(updates[0].fused_confidence, 0.6F, 1e-5);
  const auto* node = tree.search(2.25, 0.25, 0.25);
  ASSERT_NE(node, nullptr);
  const TopK* topk = tree.FindTopK(*node);
  ASSERT_NE(topk, nullptr);
  EXPECT_EQ(topk->label[1], 3);
  EXPECT_NEAR(topk->prob[1], 0.4F, 1e-5);
}

}  // namespace
}  // namespace semexp::map
