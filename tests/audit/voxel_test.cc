// One voxel's history from run.db: order, the frames join, the extent used in error messages,
// and the plan of the voxel query.
#include "pipeline/audit/voxel.h"

#include <gtest/gtest.h>

#include "tests/audit/history_db.h"

namespace semexp::audit {
namespace {

std::string Plan(db::Database& database, const std::string& sql) {
  auto q = database.Prepare("EXPLAIN QUERY PLAN " + sql);
  std::string plan;
  while (q.Step()) plan += q.Text(3) + "\n";
  return plan;
}

TEST(VoxelHistory, RowsOfTheKeyInUpdateOrderWithCameras) {
  HistoryDb h;
  const int64_t run = h.AddRun("max");
  h.AddFrame(run, "0.2", 1, 1.0, 2.0, 3.0);
  const VoxelKey key{32774, 32771, 32774};
  h.Add(run, {32774, 32771, 32775}, 19, "0.0");  // a neighbour
  h.Add(run, key, 19, "0.0", 0, 0.8, 1);
  h.Add(run, key, 23, "0.2", 1, 0.9, 2);
  h.Add(run, {32773, 32771, 32774}, 19, "0.2");

  const std::vector<Observation> history = ReadVoxelHistory(h.db(), key);
  ASSERT_EQ(history.size(), 2U);
  EXPECT_LT(history[0].id, history[1].id);
  EXPECT_EQ(history[0].frame, "0.0");
  EXPECT_FALSE(history[0].camera_W.has_value());  // no frames row
  EXPECT_EQ(history[0].fused_class, 19);
  EXPECT_EQ(history[0].observed_confidence, 0.8);
  EXPECT_EQ(history[1].frame, "0.2");
  EXPECT_EQ(history[1].iteration, 1);
  ASSERT_TRUE(history[1].camera_W.has_value());
  EXPECT_EQ(*history[1].camera_W, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(history[1].fused_class, 23);
  EXPECT_EQ(history[1].visits, 2);
  EXPECT_EQ(history[1].occupancy, 0.7);
  EXPECT_EQ(history[1].stage_run_id, run);
  EXPECT_TRUE(ReadVoxelHistory(h.db(), {1, 2, 3}).empty());
}

// A killed fuse leaves its partial rows until the next fuse succeeds; a running one is writing
// them: neither is history yet.
TEST(VoxelHistory, RowsOfFuseRunsThatDidNotEndOkAreLeftOut) {
  HistoryDb h;
  const int64_t ok = h.AddRun("max");
  const int64_t killed = h.AddRun("max", "fuse", "interrupted");
  const int64_t running = h.AddRun("max", "fuse", "running");
  const VoxelKey key{5, 6, 7};
  h.Add(ok, key, 19, "0.0");
  h.Add(ok, key, 23, "0.2");
  h.Add(killed, key, 7, "0.0");
  h.Add(running, key, 8, "0.0");
  const std::vector<Observation> history = ReadVoxelHistory(h.db(), key);
  ASSERT_EQ(history.size(), 2U);
  EXPECT_EQ(history[0].stage_run_id, ok);
  EXPECT_EQ(history[0].fused_class, 19);
  EXPECT_EQ(history[1].fused_class, 23);
  h.Add(killed, {1, 1, 1}, 7);
  EXPECT_TRUE(ReadVoxelHistory(h.db(), {1, 1, 1}).empty());
}

TEST(VoxelHistory, ExtentAndNearestVoxel) {
  HistoryDb h;
  const int64_t run = h.AddRun("max");
  EXPECT_FALSE(ReadHistoryExtent(h.db(), {0, 0, 0}).nearest.has_value());
  h.Add(run, {10, 20, 30}, 0);
  h.Add(run, {10, 20, 30}, 0);
  h.Add(run, {14, 25, 31}, 0);
  h.Add(run, {12, 18, 40}, 0);
  const HistoryExtent e = ReadHistoryExtent(h.db(), {13, 24, 30});
  EXPECT_EQ(e.min, (VoxelKey{10, 18, 30}));
  EXPECT_EQ(e.max, (VoxelKey{14, 25, 40}));
  EXPECT_EQ(e.nearest, (VoxelKey{14, 25, 31}));
  EXPECT_TRUE(e.Contains({12, 20, 35}));
  EXPECT_FALSE(e.Contains({12, 26, 35}));
  EXPECT_EQ(ReadHistoryExtent(h.db(), {0, 0, 0}).nearest, (VoxelKey{10, 20, 30}));
}

TEST(VoxelHistory, TheQueryUsesTheKeyIndexWithoutASort) {
  HistoryDb h;
  const std::string plan = Plan(h.db(), kVoxelHistorySql);
  EXPECT_NE(plan.find("USING INDEX voxel_updates_by_key (key_x=? AND key_y=? AND key_z=?)"),
            std::string::npos)
      << plan;
  EXPECT_NE(plan.find("USING INDEX sqlite_autoindex_frames_1 (timestamp=?)"), std::string::npos)
      << plan;
  EXPECT_NE(plan.find("SEARCH s USING INTEGER PRIMARY KEY"), std::string::npos) << plan;
  EXPECT_EQ(plan.find("TEMP B-TREE"), std::string::npos) << plan;
  EXPECT_EQ(plan.find("SCAN"), std::string::npos) << plan;
}

}  // namespace
}  // namespace semexp::audit
