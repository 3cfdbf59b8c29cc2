// rgb–depth association as TUM's associate.py, on hand-made stamp lists.
#include <gtest/gtest.h>

#include "pipeline/core/error.h"
#include "pipeline/import/tum.h"
#include "tests/support/temp_dir.h"

namespace semexp::import {
namespace {

using Pairs = std::vector<std::pair<size_t, size_t>>;

TEST(Associate, PairsWithinMaxDtOnly) {
  // 3.0 ↔ 3.03 is beyond 0.02; the last depth has no rgb.
  EXPECT_EQ(Associate({1.0, 2.0, 3.0}, {1.005, 2.01, 3.03, 4.0}, 0.02), (Pairs{{0, 0}, {1, 1}}));
}

TEST(Associate, MaxDtIsExclusive) {
  // Binary-exact stamps: |Δt| = 0.25 is not < 0.25.
  EXPECT_TRUE(Associate({1.0}, {1.25}, 0.25).empty());
  EXPECT_EQ(Associate({1.0}, {1.25}, 0.2500001), (Pairs{{0, 0}}));
}

TEST(Associate, GreedyBySmallestDifferenceNotByRgbOrder) {
  // Differences: a0b0 .008, a0b1 .019, a1b0 .002, a1b1 .009. Nearest-first per rgb would give
  // a0–b0, a1–b1; greedy takes a1–b0 first, then a0–b1 is the only one left.
  EXPECT_EQ(Associate({0.000, 0.010}, {0.008, 0.019}, 0.02), (Pairs{{0, 1}, {1, 0}}));
}

TEST(Associate, EachStampUsedOnce) {
  // Three rgb near one depth: only the nearest gets it.
  EXPECT_EQ(Associate({0.99, 1.0, 1.012}, {1.001}, 0.02), (Pairs{{1, 0}}));
}

TEST(Associate, TiesGoToTheSmallerStamp) {
  // Exact binary ties (0.25 each way), as associate.py's sorted (diff, a, b) tuples break them.
  EXPECT_EQ(Associate({1.0}, {1.25, 0.75}, 0.5), (Pairs{{0, 1}}));
  EXPECT_EQ(Associate({1.25, 0.75}, {1.0}, 0.5), (Pairs{{1, 0}}));
}

TEST(Associate, OutputSortedByRgbStamp) {
  EXPECT_EQ(Associate({3.0, 1.0, 2.0}, {2.001, 3.001, 1.001}, 0.02),
            (Pairs{{1, 2}, {2, 0}, {0, 1}}));
}

TEST(ReadTumListing, SkipsCommentsAndNamesBadLines) {
  testing::TempDir dir;
  testing::WriteText(dir / "rgb.txt", "# color images\n\n1.000000 rgb/1.png\n 2.5 rgb/2.png\n");
  const auto entries = ReadTumListing(dir / "rgb.txt");
  ASSERT_EQ(entries.size(), 2u);
  EXPECT_EQ(entries[0].stamp_text, "1.000000");
  EXPECT_EQ(entries[1].stamp, 2.5);
  EXPECT_EQ(entries[1].file, "rgb/2.png");

  testing::WriteText(dir / "bad.txt", "# x\n1.0 a.png\nnan b.png\n");
  try {
    ReadTumListing(dir / "bad.txt");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.field(), "line 3");
  }
  testing::WriteText(dir / "cols.txt", "1.0 a.png extra\n");
  EXPECT_THROW(ReadTumListing(dir / "cols.txt"), Error);
}

TEST(TumPreset, Freiburg) {
  const PinholeCamera fr2 = TumPreset("fr2");
  EXPECT_EQ(fr2.width, 640);
  EXPECT_EQ(fr2.fx, 520.9);
  EXPECT_EQ(fr2.cy, 249.7);
  EXPECT_EQ(TumPreset("fr3").fy, 539.2);
  EXPECT_THROW(TumPreset("fr4"), UsageError);
}

}  // namespace
}  // namespace semexp::import
