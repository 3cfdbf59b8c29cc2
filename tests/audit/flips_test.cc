// Flip counting over hand-written voxel histories: the definition, the ranking, the --class
// filter, per-class and per-mode summaries, and the plan of the one ordered scan.
#include "pipeline/audit/flips.h"

#include <gtest/gtest.h>

#include "pipeline/core/error.h"
#include "tests/audit/history_db.h"

namespace semexp::audit {
namespace {

constexpr int kWall = 0;
constexpr int kChair = 19;
constexpr int kSofa = 23;
constexpr int kTable = 15;

// The plan SQLite picks for `sql`, one detail per line.
std::string Plan(db::Database& database, const std::string& sql) {
  auto q = database.Prepare("EXPLAIN QUERY PLAN " + sql);
  std::string plan;
  while (q.Step()) plan += q.Text(3) + "\n";
  return plan;
}

TEST(Flips, CountsChangesBetweenLabelledStatesOnly) {
  HistoryDb h;
  const int64_t run = h.AddRun("max");
  const VoxelKey a{10, 10, 10};
  // chair chair sofa sofa chair: 2 flips; the first update (unlabelled → chair) is none.
  for (int c : {kChair, kChair, kSofa, kSofa, kChair}) h.Add(run, a, c);
  // An unlabelled state in between neither counts nor bridges: chair, none, sofa = 0 flips.
  const VoxelKey b{10, 10, 11};
  h.Add(run, b, kChair);
  h.Add(run, b, std::nullopt);
  h.Add(run, b, kSofa);
  // Never changes.
  const VoxelKey c{9, 0, 0};
  for (int i = 0; i < 4; ++i) h.Add(run, c, kWall);

  const FlipReport r = ScanFlips(h.db(), FlipQuery{});
  ASSERT_EQ(r.top.size(), 1U);  // only voxels that flipped are ranked
  EXPECT_EQ(r.top[0].key, a);
  EXPECT_EQ(r.top[0].updates, 5);
  EXPECT_EQ(r.top[0].flips, 2);
  EXPECT_EQ(r.top[0].first_class, kChair);
  EXPECT_EQ(r.top[0].last_class, kChair);
  EXPECT_EQ(r.top[0].stage_run_id, run);
  const FlipSummary& s = r.summary;
  EXPECT_EQ(s.voxels, 3);
  EXPECT_EQ(s.updates, 12);
  EXPECT_EQ(s.flipped_voxels, 1);
  EXPECT_EQ(s.flips, 2);
  ASSERT_EQ(s.classes.size(), 2U);
  EXPECT_EQ(s.classes.at(kChair).from, 1);
  EXPECT_EQ(s.classes.at(kChair).to, 1);
  EXPECT_EQ(s.classes.at(kSofa).from, 1);
  EXPECT_EQ(s.classes.at(kSofa).to, 1);
  EXPECT_EQ(s.pairs.size(), 2U);
  EXPECT_EQ(s.pairs.at({kChair, kSofa}), 1);
  EXPECT_EQ(s.pairs.at({kSofa, kChair}), 1);
}

TEST(Flips, RankingKeepsTheTopNByFlipsThenUpdatesThenKey) {
  HistoryDb h;
  const int64_t run = h.AddRun("max");
  // Voxel k flips k % 4 times over k % 4 + 1 + (k % 2) updates, inserted in scrambled key order.
  std::vector<VoxelFlips> expected;
  for (int i = 0; i < 40; ++i) {
    const int k = (i * 17) % 40;
    const int flips = k % 4;
    const int extra = k % 2;
    const VoxelKey key{100 + k, 5, 5};
    int cls = kChair;
    h.Add(run, key, cls);
    for (int f = 0; f < flips; ++f) {
      cls = cls == kChair ? kSofa : kChair;
      h.Add(run, key, cls);
    }
    for (int e = 0; e < extra; ++e) h.Add(run, key, cls);
    if (flips > 0) expected.push_back({key, run, flips + 1 + extra, flips, kChair, cls});
  }
  std::sort(expected.begin(), expected.end(), [](const VoxelFlips& x, const VoxelFlips& y) {
    if (x.flips != y.flips) return x.flips > y.flips;
    if (x.updates != y.updates) return x.updates > y.updates;
    return x.key < y.key;
  });
  for (size_t top : {1U, 5U, 7U, 30U, 100U}) {
    const FlipReport r = ScanFlips(h.db(), FlipQuery{std::nullopt, top});
    ASSERT_EQ(r.top.size(), std::min(top, expected.size())) << top;
    for (size_t i = 0; i < r.top.size(); ++i) {
      EXPECT_EQ(r.top[i].key, expected[i].key) << top << " " << i;
      EXPECT_EQ(r.top[i].flips, expected[i].flips);
      EXPECT_EQ(r.top[i].updates, expected[i].updates);
      EXPECT_EQ(r.top[i].last_class, expected[i].last_class);
    }
    EXPECT_EQ(r.summary.voxels, 40);  // the summary covers every voxel, whatever the top
    EXPECT_EQ(r.summary.flipped_voxels, static_cast<int64_t>(expected.size()));
  }
}

TEST(Flips, ClassFilterKeepsVoxelsEverFusedToIt) {
  HistoryDb h;
  const int64_t run = h.AddRun("max");
  const VoxelKey a{1, 1, 1};  // chair → sofa → chair
  for (int c : {kChair, kSofa, kChair}) h.Add(run, a, c);
  const VoxelKey b{2, 2, 2};  // table → chair
  for (int c : {kTable, kChair}) h.Add(run, b, c);
  const VoxelKey c{3, 3, 3};  // wall only
  h.Add(run, c, kWall);

  FlipReport r = ScanFlips(h.db(), FlipQuery{kSofa, 20});
  ASSERT_EQ(r.top.size(), 1U);
  EXPECT_EQ(r.top[0].key, a);
  EXPECT_EQ(r.summary.voxels, 1);
  EXPECT_EQ(r.summary.flips, 2);
  EXPECT_EQ(r.summary.classes.count(kTable), 0U);  // b's flip is not counted

  r = ScanFlips(h.db(), FlipQuery{kChair, 20});
  ASSERT_EQ(r.top.size(), 2U);
  EXPECT_EQ(r.top[0].key, a);
  EXPECT_EQ(r.top[1].key, b);
  EXPECT_EQ(r.summary.classes.at(kTable).from, 1);
  EXPECT_EQ(r.summary.classes.at(kChair).to, 2);

  r = ScanFlips(h.db(), FlipQuery{kWall, 20});
  EXPECT_TRUE(r.top.empty());
  EXPECT_EQ(r.summary.voxels, 1);
  EXPECT_EQ(r.summary.flips, 0);
}

TEST(Flips, SummaryPerFusionModeFollowsEachRowsFuseRun) {
  HistoryDb h;
  const int64_t max_run = h.AddRun("max");
  const int64_t bayes_run = h.AddRun("bayes");
  const int64_t other = h.AddRun("", "metrics");  // not a fuse run: "unknown"
  const VoxelKey a{7, 7, 7};
  // The same key in two fuse runs is two histories: no flip across them.
  for (int c : {kChair, kSofa}) h.Add(max_run, a, c);
  for (int c : {kTable, kTable, kSofa, kChair}) h.Add(bayes_run, a, c);
  const VoxelKey b{7, 7, 8};
  h.Add(bayes_run, b, kWall);
  h.Add(other, b, kChair);

  const FlipSummary s = SummarizeFlips(h.db());
  ASSERT_EQ(s.modes.size(), 3U);
  EXPECT_EQ(s.modes[0].fusion, "bayes");
  EXPECT_EQ(s.modes[0].stage_runs, std::vector<int64_t>{bayes_run});
  EXPECT_EQ(s.modes[0].voxels, 2);
  EXPECT_EQ(s.modes[0].updates, 5);
  EXPECT_EQ(s.modes[0].flipped_voxels, 1);
  EXPECT_EQ(s.modes[0].flips, 2);
  EXPECT_EQ(s.modes[1].fusion, "max");
  EXPECT_EQ(s.modes[1].voxels, 1);
  EXPECT_EQ(s.modes[1].updates, 2);
  EXPECT_EQ(s.modes[1].flips, 1);
  EXPECT_EQ(s.modes[2].fusion, "unknown");
  EXPECT_EQ(s.modes[2].flips, 0);
  EXPECT_EQ(s.voxels, 4);
  EXPECT_EQ(s.updates, 8);
  EXPECT_EQ(s.flips, 3);
  EXPECT_EQ(s.pairs.at({kChair, kSofa}), 1);
  EXPECT_EQ(s.pairs.at({kTable, kSofa}), 1);
  EXPECT_EQ(s.pairs.at({kSofa, kChair}), 1);
  EXPECT_EQ(s.classes.at(kSofa).to, 2);
  EXPECT_EQ(s.classes.at(kSofa).from, 1);
  // Nothing is ranked for the report.
  EXPECT_TRUE(ScanFlips(h.db(), FlipQuery{std::nullopt, 0}).top.empty());
}

TEST(Flips, EmptyHistoryAndBadClassIds) {
  HistoryDb h;
  const FlipSummary empty = SummarizeFlips(h.db());
  EXPECT_EQ(empty.voxels, 0);
  EXPECT_TRUE(empty.modes.empty());
  const int64_t run = h.AddRun("max");
  h.Add(run, {1, 2, 3}, 255);  // labels are one byte: 255 cannot be a class id
  try {
    SummarizeFlips(h.db());
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.field(), "voxel_updates.fused_class");
    EXPECT_NE(e.message().find("1,2,3"), std::string::npos) << e.what();
  }
}

TEST(Flips, RowsOfFuseRunsThatDidNotEndOkAreLeftOut) {
  HistoryDb h;
  const int64_t ok = h.AddRun("max");
  const int64_t killed = h.AddRun("max", "fuse", "interrupted");
  const VoxelKey a{10, 10, 10};
  for (int c : {kChair, kSofa}) h.Add(ok, a, c);  // 1 flip
  for (int c : {kSofa, kChair, kSofa, kChair}) h.Add(killed, a, c);
  h.Add(killed, {11, 10, 10}, kWall);
  const FlipReport r = ScanFlips(h.db(), FlipQuery{});
  ASSERT_EQ(r.top.size(), 1U);
  EXPECT_EQ(r.top[0].stage_run_id, ok);
  EXPECT_EQ(r.top[0].updates, 2);
  EXPECT_EQ(r.top[0].flips, 1);
  EXPECT_EQ(r.summary.voxels, 1);
  EXPECT_EQ(r.summary.updates, 2);
}

TEST(Flips, TheScanIsOneIndexWalkWithoutASort) {
  HistoryDb h;
  const std::string plan = Plan(h.db(), kFlipScanSql);
  EXPECT_NE(plan.find("SCAN u USING INDEX voxel_updates_by_key"), std::string::npos) << plan;
  // Each row's fuse run status: one primary-key look-up.
  EXPECT_NE(plan.find("SEARCH s USING INTEGER PRIMARY KEY"), std::string::npos) << plan;
  EXPECT_EQ(plan.find("TEMP B-TREE"), std::string::npos) << plan;
}

}  // namespace
}  // namespace semexp::audit
