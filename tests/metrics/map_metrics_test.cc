#include "pipeline/metrics/map_metrics.h"

#include <gtest/gtest.h>

#include "tests/metrics/test_world.h"

namespace semexp::metrics {
namespace {

using testing::AddBox;
using testing::EmptyWorld;

constexpr int kTable = 5;
constexpr int kVase = 7;

// Bounds [0, 4]^3 at 1 m (64 voxels). The table [0.2, 2.2] x [0.2, 1.2]^2 has the 12 surface
// voxels x 0..2, y 0..1, z 0..1; the vase [3.2, 3.8]^3 only the voxel centred at 3.5^3.
world::World TwoObjects() {
  world::World w = EmptyWorld(0, 4);
  AddBox(w, "table", kTable, {0.2, 0.2, 0.2}, {2.2, 1.2, 1.2});
  AddBox(w, "vase", kVase, {3.2, 3.2, 3.2}, {3.8, 3.8, 3.8});
  return w;
}

// Marks the voxel centred at `c` occupied with class `cls` (-1 = unlabelled).
void Occupy(map::SemanticOcTree& tree, const Eigen::Vector3d& c, int cls, float conf = 0.5F,
            int visits = 1) {
  auto* node =
      tree.updateNode(octomap::point3d(static_cast<float>(c.x()), static_cast<float>(c.y()),
                                       static_cast<float>(c.z())),
                      true);
  node->label = static_cast<uint8_t>(cls + 1);
  node->confidence = conf;
  node->visits = static_cast<uint16_t>(visits);
}

class MapMetricsTest : public ::testing::Test {
 protected:
  world::World world_ = TwoObjects();
  GroundTruth gt_ = BuildGroundTruth(world_, 1.0);
  map::SemanticOcTree tree_{1.0};
  Thresholds thresholds_;

  MapMetrics Run() { return Measure(tree_, gt_, &world_, thresholds_); }
};

TEST_F(MapMetricsTest, DetectedAtThreeVoxelsNotAtTwo) {
  ASSERT_EQ(gt_.object_surface_voxels, (std::vector<uint64_t>{12, 1}));
  Occupy(tree_, {0.5, 0.5, 0.5}, kTable);
  Occupy(tree_, {1.5, 0.5, 0.5}, kTable);
  Occupy(tree_, {2.5, 0.5, 0.5}, kVase);  // on the table's surface, wrong class
  MapMetrics m = Run();
  EXPECT_EQ(m.objects[0].surface_voxels, 12U);
  EXPECT_EQ(m.objects[0].occupied_with_class, 2U);
  EXPECT_FALSE(m.objects[0].detected);
  Occupy(tree_, {2.5, 1.5, 1.5}, kTable);
  m = Run();
  EXPECT_EQ(m.objects[0].occupied_with_class, 3U);
  EXPECT_TRUE(m.objects[0].detected);
  EXPECT_FALSE(m.objects[1].detected);
  thresholds_.min_detected_voxels = 4;
  EXPECT_FALSE(Run().objects[0].detected);
}

TEST_F(MapMetricsTest, SufficientlyLabelledAtHalfNotBelow) {
  // 4 table voxels: one confident by confidence, one by visits, two neither.
  Occupy(tree_, {0.5, 0.5, 0.5}, kTable, 0.7F);
  Occupy(tree_, {1.5, 0.5, 0.5}, kTable, 0.2F, 3);
  Occupy(tree_, {2.5, 0.5, 0.5}, kTable, 0.69F, 2);
  Occupy(tree_, {2.5, 1.5, 0.5}, kTable, 0.5F, 1);
  MapMetrics m = Run();
  EXPECT_EQ(m.objects[0].confident, 2U);
  EXPECT_TRUE(m.objects[0].sufficiently_labelled);
  thresholds_.visits = 4;  // now only the 0.7 voxel counts: 1 of 4 is below half
  m = Run();
  EXPECT_EQ(m.objects[0].confident, 1U);
  EXPECT_TRUE(m.objects[0].detected);
  EXPECT_FALSE(m.objects[0].sufficiently_labelled);
}

TEST_F(MapMetricsTest, LabelAccuracyIouAndCounts) {
  Occupy(tree_, {0.5, 0.5, 0.5}, kTable, 0.9F);
  Occupy(tree_, {1.5, 0.5, 0.5}, kTable, 0.9F);
  Occupy(tree_, {2.5, 0.5, 0.5}, kTable);
  Occupy(tree_, {0.5, 1.5, 0.5}, kVase);   // on the table: wrong
  Occupy(tree_, {3.5, 3.5, 3.5}, kVase);   // the vase: right
  Occupy(tree_, {0.5, 3.5, 0.5}, kTable);  // on no surface: not in the accuracy
  Occupy(tree_, {1.5, 1.5, 1.5}, -1);      // on the table, unlabelled: not in the accuracy
  for (int k = 0; k < 5; ++k) tree_.updateNode(octomap::point3d(3.5F, 0.5F, 0.5F), false);
  const MapMetrics m = Run();
  // Labelled on a surface: 3 + 1 + 1, right: 4.
  ASSERT_TRUE(m.label_accuracy.has_value());
  EXPECT_DOUBLE_EQ(*m.label_accuracy, 4.0 / 5.0);
  // Table: 4 occupied, 12 true, 3 both → 3 / 13. Vase: 2 occupied, 1 true, 1 both → 1 / 2.
  const ClassMetrics& table = m.classes.at(kTable);
  EXPECT_EQ(table.occupied_voxels, 4U);
  EXPECT_EQ(table.truth_voxels, 12U);
  EXPECT_DOUBLE_EQ(table.iou.value(), 3.0 / 13.0);
  EXPECT_EQ(m.classes.at(kVase).occupied_voxels, 2U);
  EXPECT_DOUBLE_EQ(m.classes.at(kVase).iou.value(), 0.5);
  EXPECT_EQ(m.counts.occupied_high_confidence, 2U);
  EXPECT_EQ(m.counts.occupied_low_confidence, 4U);
  EXPECT_EQ(m.counts.occupied_unlabelled, 1U);
  EXPECT_EQ(m.counts.free, 1U);
  EXPECT_EQ(m.counts.unknown, 64U - 8U);
  // The dense count agrees with CountVoxels on the bounds box.
  const VoxelCounts ref = CountVoxels(tree_, world_.bounds, 0.7);
  EXPECT_EQ(ref.free, m.counts.free);
  EXPECT_EQ(ref.occupied(), m.counts.occupied());
  EXPECT_EQ(ref.occupied_high_confidence, m.counts.occupied_high_confidence);
  EXPECT_EQ(ref.unknown, m.counts.unknown);
}

TEST(MapMetrics, ObservableCoverageSkipsTheInterior) {
  world::World w = EmptyWorld(0, 4);
  AddBox(w, "block", 2, {0.2, 0.2, 0.2}, {3.8, 3.8, 3.8});
  const GroundTruth gt = BuildGroundTruth(w, 1.0);
  map::SemanticOcTree tree(1.0);
  Occupy(tree, {0.5, 0.5, 0.5}, 2);
  Occupy(tree, {1.5, 1.5, 1.5}, 2);  // interior: known, but not an observable voxel
  const MapMetrics m = Measure(tree, gt, &w, Thresholds{});
  EXPECT_DOUBLE_EQ(m.counts.coverage(), 2.0 / 64.0);
  EXPECT_DOUBLE_EQ(m.coverage_observable, 1.0 / 56.0);
  // One of the two labelled voxels is on the surface, and right.
  EXPECT_DOUBLE_EQ(m.label_accuracy.value(), 1.0);
}

TEST(MapMetrics, WithoutWorldNoTruth) {
  GroundTruth gt;
  gt.grid = VoxelGrid::Of(EmptyWorld(0, 2).bounds, 1.0);
  map::SemanticOcTree tree(1.0);
  Occupy(tree, {0.5, 0.5, 0.5}, 3);
  const MapMetrics m = Measure(tree, gt, nullptr, Thresholds{});
  EXPECT_DOUBLE_EQ(m.coverage_observable, 1.0 / 8.0);
  EXPECT_FALSE(m.label_accuracy.has_value());
  EXPECT_EQ(m.classes.at(3).occupied_voxels, 1U);
  EXPECT_FALSE(m.classes.at(3).iou.has_value());
  EXPECT_TRUE(m.objects.empty());
}

}  // namespace
}  // namespace semexp::metrics
