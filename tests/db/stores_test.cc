// The typed stores of run.db: round trips, replacement in one transaction, the ok-runs-only
// reads of the voxel history, and the errors a missing stage run gives.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/db/frames.h"
#include "pipeline/db/metrics.h"
#include "pipeline/db/planner_log.h"
#include "pipeline/db/stage_runs.h"
#include "pipeline/db/voxel_updates.h"
#include "tests/db/test_util.h"

namespace semexp::db {
namespace {

using testing_util::QueryInt;

class StoreTest : public testing_util::DbTest {
 protected:
  void SetUp() override {
    DbTest::SetUp();
    db_.emplace(Database::Open(dir_ / "run.db"));
  }
  void TearDown() override {
    db_.reset();
    DbTest::TearDown();
  }
  Database& db() { return *db_; }
  int64_t AddRun(const std::string& stage, const std::string& status = "ok",
                 const std::string& options = "{}") {
    db().Prepare(
            "INSERT INTO stage_runs (stage, version, command_line, options_json, started_at,"
            " status, pid, wall_seconds) VALUES (?, '1.0', 'semexp-x', ?,"
            " '2024-01-01T00:00:00.000Z', ?, 1, 2.5)")
        .Run(stage, options, status);
    return db().LastInsertRowId();
  }

  std::optional<Database> db_;
};

TEST_F(StoreTest, LastOkRunIsTheNewestSuccessfulOne) {
  EXPECT_FALSE(LastOkRun(db(), "fuse"));
  const int64_t first = AddRun("fuse", "ok", R"({"fusion":"max"})");
  AddRun("fuse", "failed", R"({"fusion":"none"})");
  const int64_t second = AddRun("fuse", "ok", R"({"fusion":"bayes"})");
  AddRun("fuse", "running");
  AddRun("explore", "ok");
  const std::optional<RecordedRun> last = LastOkRun(db(), "fuse");
  ASSERT_TRUE(last);
  EXPECT_EQ(last->id, second);
  EXPECT_EQ(last->options_json, R"({"fusion":"bayes"})");
  EXPECT_EQ(RequireLastOkRun(db(), "fuse", "run semexp-fuse first").id, second);

  const std::vector<RecordedRun> runs = RunsOf(db(), "fuse");
  ASSERT_EQ(runs.size(), 4U);
  EXPECT_EQ(runs.front().id, first);
  EXPECT_EQ(runs[1].options_json, R"({"fusion":"none"})");
}

TEST_F(StoreTest, AMissingStageRunNamesRunDbAndTheTable) {
  AddRun("fuse", "failed");
  try {
    RequireLastOkRun(db(), "fuse", "run semexp-fuse first");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.file(), (dir_ / "run.db").string());
    EXPECT_EQ(e.field(), "stage_runs");
    EXPECT_EQ(e.message(), "no successful semexp-fuse run recorded (run semexp-fuse first)");
  }
}

TEST_F(StoreTest, LastOkRunOfEachStageAndOutputHashes) {
  AddRun("fuse", "ok", R"({"n":"1"})");
  const int64_t fuse = AddRun("fuse", "ok", R"({"n":"2"})");
  AddRun("fuse", "failed");
  const int64_t metrics = AddRun("metrics");
  std::vector<StageRunSummary> runs = LastOkRunOfEachStage(db());
  ASSERT_EQ(runs.size(), 2U);
  std::sort(runs.begin(), runs.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  EXPECT_EQ(runs[0].id, fuse);
  EXPECT_EQ(runs[0].stage, "fuse");
  EXPECT_EQ(runs[0].options_json, R"({"n":"2"})");
  EXPECT_EQ(runs[0].wall_seconds, 2.5);
  EXPECT_EQ(runs[0].peak_rss_mb, 0);  // NULL
  EXPECT_EQ(runs[1].id, metrics);

  EXPECT_FALSE(LastOutputSha256(db(), "map/map.ot"));
  const std::string a(64, 'a');
  const std::string b(64, 'b');
  const std::string c(64, 'c');
  auto artifact = db().Prepare(
      "INSERT INTO artifacts (stage_run_id, role, path, sha256, bytes) VALUES (?, ?, ?, ?, 1)");
  artifact.Run(fuse, std::string("out"), std::string("map/map.ot"), a);
  artifact.Run(metrics, std::string("out"), std::string("map/map.ot"), b);
  artifact.Run(metrics, std::string("in"), std::string("world.json"), c);
  EXPECT_EQ(LastOutputSha256(db(), "map/map.ot"), b);
  EXPECT_FALSE(LastOutputSha256(db(), "world.json"));  // only read, never written
}

FrameRow Frame(const std::string& ts, int iteration, bool labels) {
  FrameRow f;
  f.timestamp = ts;
  f.iteration = iteration;
  f.t = {1.5, -2, 0.25};
  f.qx = 0.1;
  f.qy = 0.2;
  f.qz = 0.3;
  f.qw = 0.9;
  f.rgb_file = "rgb/" + ts + ".png";
  f.depth_file = "depth/" + ts + ".png";
  if (labels) f.label_file = "labels/" + ts + ".png";
  return f;
}

TEST_F(StoreTest, FramesRoundTripInFlightOrderAndReplaceAtomically) {
  const int64_t run = AddRun("explore");
  // Flight order is not timestamp text order.
  const std::vector<FrameRow> frames = {Frame("9.5", 0, true), Frame("10.0", 1, false)};
  ReplaceFrames(db(), run, frames);
  EXPECT_EQ(ReadFrames(db()), frames);
  EXPECT_EQ(FrameCamera(db(), "10.0"), (Position{1.5, -2, 0.25}));
  EXPECT_FALSE(FrameCamera(db(), "11.0"));

  // A duplicate timestamp fails half-way: the previous rows stay.
  const std::vector<FrameRow> bad = {Frame("1", 0, false), Frame("1", 0, false)};
  EXPECT_THROW(ReplaceFrames(db(), run, bad), Error);
  EXPECT_EQ(ReadFrames(db()), frames);
  ReplaceFrames(db(), run, {Frame("1", 0, false)});
  EXPECT_EQ(ReadFrames(db()).size(), 1U);
}

PlannedIteration Planned(int iteration) {
  PlannedIteration p;
  p.iteration.iteration = iteration;
  p.iteration.flown = {1, 2, 3, 0.5};
  p.iteration.gain = 7.25;
  p.iteration.tree_size = 2;
  p.iteration.plan_seconds = 0.125;
  p.iteration.path_length = 1.5;
  p.iteration.utility = "svoi";
  p.candidates = {{0, std::nullopt, {0, 0, 1, 0}, 0, 0, false},
                  {1, 0, {1, 2, 3, 0.5}, 7.25, 7.0, true}};
  return p;
}

TEST_F(StoreTest, PlannerLogRoundTripAndReplacementCascades) {
  const int64_t explore = AddRun("explore");
  std::vector<PlannedIteration> log = {Planned(1), Planned(2)};
  ReplacePlannerLog(db(), explore, log);
  SetTerminationReason(db(), 2, "no_gain");
  SetTerminationReason(db(), 9, "labelled");  // no such iteration: nothing
  log[1].iteration.termination_reason = "no_gain";
  const std::vector<IterationRow> iterations = ReadIterations(db());
  ASSERT_EQ(iterations.size(), 2U);
  EXPECT_EQ(iterations[0], log[0].iteration);
  EXPECT_EQ(iterations[1], log[1].iteration);
  EXPECT_EQ(ReadCandidates(db(), 2), log[1].candidates);
  EXPECT_TRUE(ReadCandidates(db(), 3).empty());

  const int64_t replay = AddRun("replay");
  std::vector<CandidateScoreRow> scores = {{1, 1, "volumetric", 1, 2, false},
                                           {1, 0, "volumetric", 0, 0, true},
                                           {1, 1, "volumetric", 3, 4, true}};
  ReplaceCandidateScores(db(), replay, scores);
  // The later row of one (iteration, node, utility) replaces the earlier.
  EXPECT_EQ(ReadCandidateScores(db()), (std::vector<CandidateScoreRow>{scores[1], scores[2]}));
  ReplaceCandidateScores(db(), replay, {scores[0]});
  EXPECT_EQ(ReadCandidateScores(db()), (std::vector<CandidateScoreRow>{scores[0]}));

  // A new log replaces the old one and, by cascade, the candidates and their scores.
  ReplacePlannerLog(db(), explore, {Planned(1)});
  EXPECT_EQ(ReadIterations(db()).size(), 1U);
  EXPECT_TRUE(ReadCandidates(db(), 2).empty());
  EXPECT_TRUE(ReadCandidateScores(db()).empty());

  // A log that fails half-way (a candidate twice) leaves the previous one.
  std::vector<PlannedIteration> bad = {Planned(5)};
  bad[0].candidates.push_back(bad[0].candidates.back());
  EXPECT_THROW(ReplacePlannerLog(db(), explore, bad), Error);
  ASSERT_EQ(ReadIterations(db()).size(), 1U);
  EXPECT_EQ(ReadIterations(db())[0].iteration, 1);
}

VoxelUpdateRow Update(UpdateKey key, std::optional<int> fused, int visits) {
  VoxelUpdateRow u;
  u.key = key;
  u.observed_class = fused;
  u.observed_conf = fused ? std::optional<double>(0.5) : std::nullopt;
  u.fused_class = fused;
  u.fused_conf = fused ? std::optional<double>(0.75) : std::nullopt;
  u.visits = visits;
  u.occupancy = 0.7;
  return u;
}

TEST_F(StoreTest, VoxelHistoryReadsOnlyOkRunsInUpdateOrder) {
  const int64_t ok = AddRun("fuse");
  const int64_t killed = AddRun("fuse", "interrupted");
  EXPECT_FALSE(HasVoxelUpdates(db()));
  ReplaceFrames(db(), ok, {Frame("0.1", 1, false)});
  const UpdateKey key{5, 6, 7};
  const std::vector<VoxelUpdateRow> first = {Update(key, 3, 1), Update({1, 2, 3}, 4, 1)};
  const std::vector<VoxelUpdateRow> second = {Update(key, std::nullopt, 2)};
  InsertVoxelUpdates(db(), ok, "0.0", 0, first);
  InsertVoxelUpdates(db(), ok, "0.1", 1, second);
  InsertVoxelUpdates(db(), killed, "0.0", 0, first);
  EXPECT_TRUE(HasVoxelUpdates(db()));

  const std::vector<VoxelHistoryRow> history = ReadVoxelHistoryRows(db(), key);
  ASSERT_EQ(history.size(), 2U);
  EXPECT_LT(history[0].id, history[1].id);
  EXPECT_EQ(history[0].stage_run_id, ok);
  EXPECT_EQ(history[0].frame, "0.0");
  EXPECT_EQ(history[0].update, first[0]);
  EXPECT_FALSE(history[0].camera);
  EXPECT_EQ(history[1].iteration, 1);
  EXPECT_EQ(history[1].update, second[0]);
  EXPECT_EQ(history[1].camera, (Position{1.5, -2, 0.25}));

  KeyUpdates updates(db());
  std::vector<KeyUpdateRow> rows;
  updates.Read(key, rows);
  ASSERT_EQ(rows.size(), 2U);
  EXPECT_EQ(rows[0].frame, "0.0");
  EXPECT_EQ(rows[0].fused_class, 3);
  EXPECT_EQ(rows[0].fused_conf, 0.75);
  EXPECT_EQ(rows[1].fused_class, std::nullopt);
  EXPECT_EQ(rows[1].visits, 2);
  updates.Read({9, 9, 9}, rows);
  EXPECT_TRUE(rows.empty());

  std::vector<FusedClassRow> scanned;
  ScanFusedClasses(db(), [&](const FusedClassRow& r) { scanned.push_back(r); });
  ASSERT_EQ(scanned.size(), 3U);  // key order, then id order; the killed run's rows left out
  EXPECT_EQ(scanned[0].key, (UpdateKey{1, 2, 3}));
  EXPECT_EQ(scanned[1].key, key);
  EXPECT_EQ(scanned[1].fused_class, 3);
  EXPECT_EQ(scanned[2].fused_class, std::nullopt);

  std::vector<UpdateKey> keys;
  ScanUpdateKeys(db(), [&](const UpdateKey& k) { keys.push_back(k); });
  EXPECT_EQ(keys, (std::vector<UpdateKey>{{1, 2, 3}, key}));

  DeleteVoxelUpdatesExcept(db(), ok);
  EXPECT_EQ(QueryInt(db(), "SELECT count(*) FROM voxel_updates"), 3);
  DeleteVoxelUpdatesOf(db(), ok);
  EXPECT_FALSE(HasVoxelUpdates(db()));
}

MetricsTables Tables(int iterations) {
  MetricsTables t;
  t.objects = {{1, "chair_1", 19, "chair", 40}, {2, "person_1", 12, "person", 25}};
  for (int i = 0; i < iterations; ++i) {
    t.iterations.push_back(
        {i, 0.1 * i, 0.2 * i, 10, 2, 3, 4, 5, i == 0 ? std::nullopt : std::optional<double>(0.5),
         i == 1 ? std::optional<double>(0.25) : std::nullopt,
         i == 0 ? std::nullopt : std::optional<double>(0.125 * i)});
    t.classes.push_back({i, 12, i, std::nullopt});
    t.classes.push_back({i, 19, 0, 0.25});
    t.object_rows.push_back({i, 1, 40, i, i > 0, false});
    t.object_rows.push_back({i, 2, 25, 3, true, true});
  }
  t.calibration = {{0, 0, 0, 0}, {7, 20, 14.5, 15}, {9, 3, 2.9, 3}};
  t.sufficiency = {{0.5, 1, 2}, {0.5, 3, 1}, {0.9, 1, 1}};
  return t;
}

TEST_F(StoreTest, MetricsRoundTripAndReplaceInOneTransaction) {
  const int64_t run = AddRun("metrics", "ok", R"({"confidence-threshold":"0.7"})");
  EXPECT_FALSE(MetricsRunOptionsJson(db()));
  const MetricsTables tables = Tables(3);
  ReplaceMetrics(db(), run, tables);
  EXPECT_EQ(ReadMetrics(db()), tables);
  EXPECT_EQ(ReadIterationMetrics(db()), tables.iterations);
  EXPECT_EQ(MetricsRunOptionsJson(db()), R"({"confidence-threshold":"0.7"})");

  const std::vector<ClassMetricsRow> all = ReadClassMetrics(db());
  ASSERT_EQ(all.size(), 6U);
  EXPECT_EQ(all[0].class_id, 12);  // by class, then iteration
  EXPECT_EQ(all[2].iteration, 2);
  EXPECT_EQ(all[3].class_id, 19);
  const std::vector<ClassMetricsRow> occupied = ReadClassMetrics(db(), ClassRows::kEverOccupied);
  ASSERT_EQ(occupied.size(), 3U);  // class 19 never has an occupied voxel
  EXPECT_EQ(occupied[0].occupied_voxels, 0);
  EXPECT_EQ(occupied[0].iou, std::nullopt);

  const std::vector<NamedObjectMetrics> last = ReadObjectMetricsAt(db(), 2);
  ASSERT_EQ(last.size(), 2U);
  EXPECT_EQ(last[0].name, "chair_1");
  EXPECT_EQ(last[0].class_name, "chair");
  EXPECT_EQ(last[0].metrics, tables.object_rows[4]);
  EXPECT_EQ(last[1].metrics, tables.object_rows[5]);

  // A replacement that fails half-way (an object row of an unknown object) leaves all four
  // tables as they were.
  MetricsTables bad = Tables(1);
  bad.object_rows.push_back({0, 99, 1, 1, true, true});
  EXPECT_THROW(ReplaceMetrics(db(), run, bad), Error);
  EXPECT_EQ(ReadMetrics(db()), tables);
  // A class row of an iteration without its row is refused, not dropped.
  bad = Tables(1);
  bad.classes.push_back({7, 12, 1, std::nullopt});
  EXPECT_THROW(ReplaceMetrics(db(), run, bad), Error);
  EXPECT_EQ(ReadMetrics(db()), tables);

  ReplaceMetrics(db(), run, Tables(1));
  EXPECT_EQ(ReadMetrics(db()), Tables(1));
  ReplaceMetrics(db(), run, {});
  EXPECT_EQ(ReadMetrics(db()), MetricsTables{});
}

}  // namespace
}  // namespace semexp::db
