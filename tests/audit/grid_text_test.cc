// The audit's key arithmetic against OctoMap's own, and its output helpers.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <random>
#include <sstream>

#include "pipeline/audit/grid.h"
#include "pipeline/audit/text.h"
#include "pipeline/core/error.h"

namespace semexp::audit {
namespace {

TEST(MapGrid, KeysAndCentresAreOctoMaps) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> coord(-20, 20);
  for (double resolution : {0.15, 0.05, 0.1, 0.2}) {
    const MapGrid grid(resolution);
    octomap::OcTree tree(resolution);
    for (int i = 0; i < 2000; ++i) {
      const Eigen::Vector3d p(coord(rng), coord(rng), coord(rng));
      octomap::OcTreeKey expected;
      ASSERT_TRUE(tree.coordToKeyChecked(p.x(), p.y(), p.z(), expected));
      const std::optional<VoxelKey> key = grid.KeyOf(p);
      ASSERT_TRUE(key.has_value());
      EXPECT_EQ(key->x, expected[0]);
      EXPECT_EQ(key->y, expected[1]);
      EXPECT_EQ(key->z, expected[2]);
      const octomap::point3d c = tree.keyToCoord(expected);
      const Eigen::Vector3d centre = grid.Centre(*key);
      EXPECT_NEAR(centre.x(), c.x(), 1e-5);
      EXPECT_NEAR(centre.y(), c.y(), 1e-5);
      EXPECT_NEAR(centre.z(), c.z(), 1e-5);
    }
  }
  // On voxel boundaries and beyond the tree's extent.
  const MapGrid grid(0.15);
  EXPECT_EQ(grid.KeyOf({0, 0, 0})->x, 32768);
  EXPECT_EQ(grid.KeyOf({-1e-9, 0, 0})->x, 32767);
  EXPECT_EQ(grid.KeyOf({1.0, 0.5, 1.0}), (VoxelKey{32774, 32771, 32774}));
  EXPECT_FALSE(grid.KeyOf({1e5, 0, 0}).has_value());
  EXPECT_FALSE(grid.KeyOf({0, -1e5, 0}).has_value());
  EXPECT_FALSE(grid.KeyOf({0, 0, std::nan("")}).has_value());
  EXPECT_EQ(VoxelKey({1, 22, 333}).Text(), "1,22,333");
}

TEST(Text, TableAlignsColumns) {
  using A = Table::Align;
  Table t({{"name", A::kLeft}, {"n", A::kRight}, {"note", A::kLeft}});
  t.AddRow({"chair", "7", "a"});
  t.AddRow({"swivel chair", "1234", ""});
  EXPECT_EQ(t.Text(),
            "name             n  note\n"
            "chair            7  a\n"
            "swivel chair  1234\n");
  EXPECT_THROW(t.AddRow({"x"}), std::logic_error);
}

TEST(Text, CsvQuotesOnlyWhatNeedsIt) {
  EXPECT_EQ(CsvLine({"a", "", "b c"}), "a,,b c\n");
  EXPECT_EQ(CsvLine({"x,y", "say \"hi\""}), "\"x,y\",\"say \"\"hi\"\"\"\n");
}

TEST(Text, NumbersReadBackExactly) {
  // Confidences are floats stored as doubles: the shortest text of the float.
  EXPECT_EQ(FloatText(static_cast<double>(0.8F)), "0.8");
  EXPECT_EQ(FloatText(static_cast<double>(0.5F * (0.8F + 0.6F))), "0.70000005");
  EXPECT_EQ(std::stof(FloatText(static_cast<double>(0.9F * 0.9F))), 0.9F * 0.9F);
  EXPECT_EQ(FloatValue(static_cast<double>(0.8F)), 0.8);
  EXPECT_EQ(FixedText(1.23456, 2), "1.23");
  EXPECT_EQ(FixedText(-0.0001, 3), "0.000");
  EXPECT_EQ(FixedText(-0.5, 1), "-0.5");
  EXPECT_EQ(FixedValue(0.22499999999999998, 4), 0.225);
}

TEST(Text, FormatsAndClosestNames) {
  EXPECT_EQ(ParseFormat("csv", "--format"), Format::kCsv);
  try {
    ParseFormat("xml", "--format");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kUsage);
    EXPECT_EQ(e.field(), "--format");
  }
  EXPECT_EQ(ClosestNames({"wall", "floor", "chair", "armchair", "table"}, "chiar", 1), "chair");
  EXPECT_EQ(ClosestNames({"sofa", "bed", "table"}, "tabel", 2), "table, bed");
  EXPECT_EQ(ClosestNames({"a"}, "zzz"), "a");
}

}  // namespace
}  // namespace semexp::audit
