// semexp-render's metric plots: reading run.db, series built from the metrics, class colours.
#include "pipeline/stages/render_plots.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/core/labels.h"
#include "pipeline/db/database.h"
#include "pipeline/plot/plot.h"
#include "tests/support/temp_dir.h"

namespace semexp::stages {
namespace {

using semexp::testing::TempDir;

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

TEST(ClassColors, OwnColourWhenItShowsAndDiffersElsePalette) {
  const std::vector<std::string> palette = plot::Palette();
  const std::vector<std::string> colors = ClassColors({
      {120, 120, 120},  // wall: kept
      {120, 120, 80},   // ceiling: too close to wall
      {230, 230, 230},  // windowpane: too pale on white
      {150, 5, 61},     // person: kept
      {120, 120, 120},  // the same as wall again
  });
  ASSERT_EQ(colors.size(), 5U);
  EXPECT_EQ(colors[0], "#787878");
  EXPECT_EQ(colors[1], Lower(palette[0]));
  EXPECT_EQ(colors[2], Lower(palette[1]));
  EXPECT_EQ(colors[3], "#96053d");
  EXPECT_EQ(colors[4], Lower(palette[2]));
}

RunMetrics SmallRun() {
  RunMetrics m;
  m.iteration = {0, 1, 2};
  m.coverage_bounds = {0.125, 0.5, 0.75};
  m.coverage_observable = {0.25, 0.625, 1};
  m.free = {10, 200, 3000};
  m.occupied_unlabelled = {0, 1, 2};
  m.occupied_low_conf = {1, 5, 7};
  m.occupied_high_conf = {0, 3, 9};
  m.unknown = {5000, 4000, 1000};
  m.class_voxels[0] = {1, 2, 3};   // wall
  m.class_voxels[12] = {0, 4, 8};  // person: most at the end
  m.confidence_threshold = "0.55";
  return m;
}

TEST(RunPlots, CoverageInPercentVoxelTypesAndClasses) {
  const LabelSet labels = LabelSet::LoadNamed("ade20k150");
  const std::vector<plot::Plot> plots = RunPlots(SmallRun(), labels, "svoi");
  ASSERT_EQ(plots.size(), 3U);
  const plot::Plot& coverage = plots[0];
  EXPECT_EQ(coverage.name, "coverage");
  EXPECT_EQ(coverage.title, "svoi: coverage");
  ASSERT_EQ(coverage.series.size(), 2U);
  EXPECT_EQ(coverage.series[0].x, (std::vector<double>{0, 1, 2}));
  EXPECT_EQ(coverage.series[0].y, (std::vector<double>{12.5, 50, 75}));
  EXPECT_EQ(coverage.series[1].y, (std::vector<double>{25, 62.5, 100}));
  EXPECT_EQ(coverage.ymax, 100);

  const plot::Plot& types = plots[1];
  EXPECT_EQ(types.name, "voxel_types");
  ASSERT_EQ(types.series.size(), 5U);
  EXPECT_EQ(types.series[0].title, "free");
  EXPECT_EQ(types.series[1].title, "occupied, unlabelled");
  EXPECT_EQ(types.series[2].title, "occupied, conf < 0.55");
  EXPECT_EQ(types.series[3].title, "occupied, conf ≥ 0.55");
  EXPECT_EQ(types.series[4].title, "unknown");
  EXPECT_EQ(types.series[3].y, (std::vector<double>{0, 3, 9}));

  const plot::Plot& classes = plots[2];
  EXPECT_EQ(classes.name, "classes");
  ASSERT_EQ(classes.series.size(), 2U);
  EXPECT_EQ(classes.series[0].title, "person");  // most voxels first
  EXPECT_EQ(classes.series[0].color, "#96053d");
  EXPECT_EQ(classes.series[1].title, "wall");
  EXPECT_EQ(classes.series[1].y, (std::vector<double>{1, 2, 3}));
  for (const plot::Plot& p : plots) EXPECT_NO_THROW(p.Check()) << p.name;
}

TEST(RunPlots, NoClassesPlotWithoutClassVoxels) {
  RunMetrics m = SmallRun();
  m.class_voxels.clear();
  EXPECT_EQ(RunPlots(m, LabelSet::LoadNamed("ade20k150"), "r").size(), 2U);
}

TEST(ReadRunMetrics, ReadsRowsClassesWithVoxelsAndTheThreshold) {
  TempDir dir;
  const fs::path path = dir / "run.db";
  db::Database database = db::Database::Open(path);
  try {
    ReadRunMetrics(database, path);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              path.string() + ": iteration_metrics: empty (run semexp-metrics first)");
  }
  database.Exec(
      "INSERT INTO stage_runs (id, stage, version, command_line, options_json, started_at,"
      " status, pid) VALUES (7, 'metrics', '0', 'semexp-metrics',"
      " '{\"confidence-threshold\":\"0.65\"}', '2024-01-01T00:00:00.000Z', 'ok', 1);"
      "INSERT INTO iteration_metrics VALUES (0, 0.25, 0.5, 10, 0, 1, 2, 90, NULL, 7, NULL, NULL);"
      "INSERT INTO iteration_metrics VALUES (1, 0.5, 0.75, 20, 1, 2, 3, 80, NULL, 7, NULL, NULL);"
      "INSERT INTO class_metrics VALUES (0, 0, 0, NULL, 7), (1, 0, 5, NULL, 7);"
      "INSERT INTO class_metrics VALUES (0, 3, 0, NULL, 7), (1, 3, 0, NULL, 7);"
      "INSERT INTO class_metrics VALUES (1, 4, 2, NULL, 7);");
  const RunMetrics m = ReadRunMetrics(database, path);
  EXPECT_EQ(m.iteration, (std::vector<double>{0, 1}));
  EXPECT_EQ(m.coverage_bounds, (std::vector<double>{0.25, 0.5}));
  EXPECT_EQ(m.coverage_observable, (std::vector<double>{0.5, 0.75}));
  EXPECT_EQ(m.free, (std::vector<double>{10, 20}));
  EXPECT_EQ(m.occupied_unlabelled, (std::vector<double>{0, 1}));
  EXPECT_EQ(m.occupied_low_conf, (std::vector<double>{1, 2}));
  EXPECT_EQ(m.occupied_high_conf, (std::vector<double>{2, 3}));
  EXPECT_EQ(m.unknown, (std::vector<double>{90, 80}));
  ASSERT_EQ(m.class_voxels.size(), 2U);  // class 3 never had a voxel
  EXPECT_EQ(m.class_voxels.at(0), (std::vector<double>{0, 5}));
  ASSERT_EQ(m.class_voxels.at(4).size(), 2U);
  EXPECT_TRUE(std::isnan(m.class_voxels.at(4)[0]));  // no row: no value
  EXPECT_EQ(m.class_voxels.at(4)[1], 2);
  EXPECT_EQ(m.confidence_threshold, "0.65");
}

}  // namespace
}  // namespace semexp::stages
