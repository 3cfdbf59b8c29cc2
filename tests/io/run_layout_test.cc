// The run directory's paths: one name for each, relative when rooted at an empty path.
#include "pipeline/io/run_layout.h"

#include <gtest/gtest.h>

namespace semexp::io {
namespace {

TEST(RunLayout, NamesEveryPathOfARunDirectory) {
  const RunLayout run("runs/a");
  EXPECT_EQ(run.db(), fs::path("runs/a/run.db"));
  EXPECT_EQ(run.world(), fs::path("runs/a/world.json"));
  EXPECT_EQ(run.flight(), fs::path("runs/a/flight"));
  EXPECT_EQ(run.flight_yaml(), fs::path("runs/a/flight/flight.yaml"));
  EXPECT_EQ(run.segmentation(), fs::path("runs/a/segmentation"));
  EXPECT_EQ(run.clouds(), fs::path("runs/a/clouds"));
  EXPECT_EQ(run.cloud("12.5"), fs::path("runs/a/clouds/12.5.pcd"));
  EXPECT_EQ(run.map().dir(), fs::path("runs/a/map"));
  EXPECT_EQ(run.map().map_ot(), fs::path("runs/a/map/map.ot"));
  EXPECT_EQ(run.map().map_bt(), fs::path("runs/a/map/map.bt"));
  EXPECT_EQ(run.map().map_color_ot(), fs::path("runs/a/map/map_color.ot"));
  EXPECT_EQ(run.map().explore_final_ot(), fs::path("runs/a/map/explore_final.ot"));
  EXPECT_EQ(run.map().changes_log(), fs::path("runs/a/map/changes.log"));
  EXPECT_EQ(run.map().snapshot(7), fs::path("runs/a/map/snapshots/iter_0007.ot"));
  EXPECT_EQ(run.metrics().iterations_csv(), fs::path("runs/a/metrics/iterations.csv"));
  EXPECT_EQ(run.metrics().classes_csv(), fs::path("runs/a/metrics/classes.csv"));
  EXPECT_EQ(run.metrics().objects_csv(), fs::path("runs/a/metrics/objects.csv"));
  EXPECT_EQ(run.figures().plots(), fs::path("runs/a/figures/plots"));

  const RunLayout relative{fs::path()};
  EXPECT_EQ(relative.map().map_ot().generic_string(), "map/map.ot");
  EXPECT_EQ(relative.world().generic_string(), "world.json");
  // A staging directory stands in for one of the run's directories.
  EXPECT_EQ(MapLayout("runs/a/.map.tmp-1").map_ot(), fs::path("runs/a/.map.tmp-1/map.ot"));
}

TEST(RunLayout, SnapshotNamesRoundTrip) {
  EXPECT_EQ(MapLayout::SnapshotName(0), "iter_0000.ot");
  EXPECT_EQ(MapLayout::SnapshotName(123), "iter_0123.ot");
  EXPECT_EQ(MapLayout::SnapshotIteration("iter_0123.ot"), 123);
  EXPECT_EQ(MapLayout::SnapshotIteration(MapLayout::SnapshotName(9999)), 9999);
  EXPECT_EQ(MapLayout::SnapshotIteration("iter_12345.ot"), std::nullopt);
  EXPECT_EQ(MapLayout::SnapshotIteration("iter_01a3.ot"), std::nullopt);
  EXPECT_EQ(MapLayout::SnapshotIteration("iter_0123.bt"), std::nullopt);
  EXPECT_EQ(MapLayout::SnapshotIteration("map.ot"), std::nullopt);
}

}  // namespace
}  // namespace semexp::io
