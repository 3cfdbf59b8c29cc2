// One voxel's ground truth is the metrics module's, and the history plot's series.
#include <gtest/gtest.h>

#include <cmath>

#include "pipeline/audit/history_plot.h"
#include "pipeline/audit/truth.h"
#include "pipeline/metrics/ground_truth.h"

namespace semexp::audit {
namespace {

TEST(Truth, EveryVoxelAgreesWithTheMetricsGroundTruth) {
  const world::World world =
      world::LoadWorld(std::string(SEMEXP_SOURCE_DIR) + "/data/worlds/simple_room.json");
  const MapGrid grid(0.15);
  const metrics::GroundTruth gt = metrics::BuildGroundTruth(world, grid.resolution());
  ASSERT_GT(gt.grid.size(), 0U);
  uint64_t surfaces = 0;
  for (uint64_t i = 0; i < gt.grid.size(); ++i) {
    const VoxelKey key{static_cast<int>(gt.grid.Key(i, 0)), static_cast<int>(gt.grid.Key(i, 1)),
                       static_cast<int>(gt.grid.Key(i, 2))};
    const VoxelTruth truth = TruthAt(world, grid, key);
    ASSERT_TRUE(truth.in_bounds);
    std::vector<uint32_t> objects;
    for (const world::Object* o : truth.surface_of) {
      objects.push_back(static_cast<uint32_t>(o - world.objects.data()));
    }
    std::vector<uint32_t> expected = gt.SurfaceObjects(i);
    std::sort(expected.begin(), expected.end());
    ASSERT_EQ(objects, expected) << key.Text();
    surfaces += objects.empty() ? 0 : 1;
    if (objects.empty() && truth.inside != nullptr) {
      EXPECT_TRUE(truth.inside->Contains(grid.Centre(key)));
    }
  }
  EXPECT_GT(surfaces, 100U);
  // Outside the bounds grid nothing is known.
  const VoxelTruth outside = TruthAt(world, grid, *grid.KeyOf({10, 0, 1}));
  EXPECT_FALSE(outside.in_bounds);
  EXPECT_TRUE(outside.surface_of.empty());
}

Observation Obs(int observed, double oconf, int fused, double fconf, int64_t run = 1) {
  Observation o;
  o.stage_run_id = run;
  o.observed_class = observed;
  o.observed_confidence = oconf;
  o.fused_class = fused;
  o.fused_confidence = fconf;
  return o;
}

TEST(HistoryPlot, FusedLineObservedDiamondsAndFlipMarks) {
  const std::vector<Observation> history = {Obs(19, 0.8, 19, 0.8), Obs(23, 0.9, 23, 0.81),
                                            Obs(23, 0.5, 23, 0.655), Obs(19, 0.9, 19, 0.81, 2)};
  EXPECT_FALSE(IsFlip(history, 0));
  EXPECT_TRUE(IsFlip(history, 1));
  EXPECT_FALSE(IsFlip(history, 2));
  EXPECT_FALSE(IsFlip(history, 3));  // another fuse run's history starts there
  const plot::Plot p = HistoryPlot("v", "1,2,3", history, {"chair", "sofa", "sofa", "chair"});
  EXPECT_NO_THROW(p.Check());
  EXPECT_EQ(p.title, "voxel 1,2,3: chair > sofa (2)");
  ASSERT_EQ(p.series.size(), 4U);
  EXPECT_EQ(p.series[0].x, (std::vector<double>{1, 2, 3, 4}));
  EXPECT_EQ(p.series[0].y, (std::vector<double>{0.8, 0.81, 0.655, 0.81}));
  // Upper and lower half diamonds around each observation, NaN between them.
  for (size_t s : {1U, 2U}) {
    ASSERT_EQ(p.series[s].x.size(), 16U);
    EXPECT_DOUBLE_EQ(p.series[s].x[1], 1);
    EXPECT_DOUBLE_EQ(p.series[s].y[0], 0.8);
    EXPECT_DOUBLE_EQ(p.series[s].y[2], 0.8);
    EXPECT_TRUE(std::isnan(p.series[s].y[3]));
    EXPECT_DOUBLE_EQ(p.series[s].y[5], 0.9 + (s == 1 ? 0.03 : -0.03));
  }
  EXPECT_EQ(p.series[3].x, (std::vector<double>{2, 2, 2}));
  EXPECT_TRUE(p.series[3].dashed);
}

}  // namespace
}  // namespace semexp::audit
