// semexp-explore and semexp-replay end to end: determinism, the offline chain reproducing the
// loop's map, replay, bad input, and the paper's house with every utility.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>

#include "pipeline/core/fs.h"
#include "pipeline/core/labels.h"
#include "pipeline/db/database.h"
#include "pipeline/io/map_io.h"
#include "pipeline/metrics/voxel_counts.h"
#include "pipeline/planner/exhaustive.h"
#include "pipeline/planner/utility.h"
#include "pipeline/planner/visibility.h"
#include "pipeline/stages/explore_options.h"
#include "pipeline/world/world.h"
#include "tests/support/run_command.h"
#include "tests/support/stage_test.h"

namespace semexp {

using namespace semexp::io;  // the file formats under test
namespace {

using testing::CommandResult;
using testing::CountLines;
using testing::ReadText;
using testing::RunStage;
using testing::TempDir;
using testing::WriteText;

std::string World(const std::string& name) { return testing::WorldFile(name); }

// Small and fast: the simple room, 8 iterations, 160 x 120 images.
std::string SmallArgs(const fs::path& run, int seed = 1) {
  return "--quiet --world " + World("simple_room") + " --iterations 8 --width 160 --height 120" +
         " --seed " + std::to_string(seed) + " --run " + run.string();
}

// The planner log without its wall-clock column.
std::string PlannerLog(const fs::path& run) {
  db::Database database = db::Database::Open(run / "run.db");
  std::string log;
  auto it = database.Prepare(
      "SELECT iteration, x, y, z, yaw, gain, tree_size, path_length, utility,"
      " coalesce(termination_reason, '') FROM iterations ORDER BY iteration");
  while (it.Step()) {
    for (int c = 0; c < 10; ++c)
      log += (c == 8 || c == 9 ? it.Text(c) : std::to_string(it.Double(c))) + " ";
    log += "\n";
  }
  auto cand = database.Prepare(
      "SELECT iteration, node, coalesce(parent, -1), x, y, z, yaw, gain, branch_gain, chosen"
      " FROM candidates ORDER BY iteration, node");
  while (cand.Step()) {
    for (int c = 0; c < 10; ++c) log += std::to_string(cand.Double(c)) + " ";
    log += "\n";
  }
  return log;
}

// The offline chain (segment, annotate, fuse with their defaults) rebuilds the loop's map
// exactly, and replay reproduces every recorded decision on it.
void ExpectOfflineChainReproducesTheLoop(const fs::path& run) {
  const std::string quiet = "--quiet --run " + run.string();
  for (const char* stage : {"semexp-segment", "semexp-annotate", "semexp-fuse"}) {
    ASSERT_EQ(RunStage(stage, quiet).exit_code, 0) << stage;
  }
  EXPECT_EQ(Sha256File(run / "map" / "map.ot"), Sha256File(run / "map" / "explore_final.ot"));
  const CommandResult verify = RunStage("semexp-replay", quiet + " --mode verify");
  EXPECT_EQ(verify.exit_code, 0) << verify.err;
}

int64_t Count(const fs::path& run, const std::string& sql) {
  db::Database database = db::Database::Open(run / "run.db");
  auto q = database.Prepare(sql);
  EXPECT_TRUE(q.Step());
  return q.Int64(0);
}

TEST(Explore, SameSeedSameFlightAndLogOtherSeedOtherFlight) {
  TempDir dir;
  ASSERT_EQ(RunStage("semexp-explore", SmallArgs(dir / "a")).exit_code, 0);
  ASSERT_EQ(RunStage("semexp-explore", SmallArgs(dir / "b")).exit_code, 0);
  ASSERT_EQ(RunStage("semexp-explore", SmallArgs(dir / "c", 2)).exit_code, 0);
  const std::string gt_a = ReadText(dir / "a" / "flight" / "groundtruth.txt");
  EXPECT_EQ(gt_a, ReadText(dir / "b" / "flight" / "groundtruth.txt"));
  EXPECT_NE(gt_a, ReadText(dir / "c" / "flight" / "groundtruth.txt"));
  EXPECT_EQ(PlannerLog(dir / "a"), PlannerLog(dir / "b"));
  EXPECT_EQ(Sha256File(dir / "a" / "map" / "explore_final.ot"),
            Sha256File(dir / "b" / "map" / "explore_final.ot"));
  EXPECT_EQ(Count(dir / "a", "SELECT count(*) FROM iterations"), 8);
  EXPECT_EQ(Count(dir / "a", "SELECT count(*) FROM frames"),
            12 + 8);  // take-off turn + 1 per iteration
}

TEST(Explore, OfflineChainReproducesTheLoopsMapAndReplayVerifies) {
  TempDir dir;
  const fs::path run = dir / "run";
  ASSERT_EQ(RunStage("semexp-explore", SmallArgs(run)).exit_code, 0);
  ExpectOfflineChainReproducesTheLoop(run);
  const std::string quiet = "--quiet --run " + run.string();
  const CommandResult cf = RunStage("semexp-replay", quiet + " --mode counterfactual");
  ASSERT_EQ(cf.exit_code, 0) << cf.err;
  EXPECT_EQ(Count(run, "SELECT count(DISTINCT utility) FROM candidate_scores"), 7);
  EXPECT_EQ(Count(run, "SELECT count(*) FROM candidate_scores"),
            7 * Count(run, "SELECT count(*) FROM candidates"));
  // One chosen candidate per iteration and utility; for the run's own utility it is the
  // candidate the run chose.
  EXPECT_EQ(Count(run, "SELECT count(*) FROM candidate_scores WHERE chosen = 1"), 7 * 8);
  EXPECT_EQ(
      Count(run,
            "SELECT count(*) FROM candidate_scores s JOIN candidates c USING (iteration, node)"
            " WHERE s.utility = 'volumetric' AND s.chosen = 1 AND c.chosen = 1"),
      8);

  // A tampered decision is found and named.
  {
    db::Database database = db::Database::Open(run / "run.db");
    database.Exec("UPDATE iterations SET x = x + 0.01 WHERE iteration = 5");
  }
  const CommandResult bad = RunStage("semexp-replay", quiet + " --mode verify");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("iteration 5: decision differs"), std::string::npos) << bad.err;
}

// Sensing in flight: every edge is sensed every 1 / rate seconds of its flight time, on the
// segment between the flown views, and ends with the frame at the reached node; the offline chain
// still reproduces the loop's map and replay still reproduces every decision.
TEST(Explore, SensingInFlightFramesAlongEachEdge) {
  TempDir dir;
  const fs::path run = dir / "run";
  const double rate = 2;  // Hz
  ASSERT_EQ(RunStage("semexp-explore", SmallArgs(run) + " --sense-in-flight true --sense-rate 2")
                .exit_code,
            0);
  const world::World world = world::LoadWorld(World("simple_room"));
  db::Database database = db::Database::Open(run / "run.db");
  struct Frame {
    double t;
    int iteration;
    Eigen::Vector3d p;
  };
  std::vector<Frame> frames;
  auto fq = database.Prepare("SELECT timestamp, iteration, tx, ty, tz FROM frames ORDER BY CAST(timestamp AS REAL)");
  while (fq.Step()) {
    frames.push_back({std::stod(fq.Text(0)), static_cast<int>(fq.Int64(1)),
                      {fq.Double(2), fq.Double(3), fq.Double(4)}});
  }
  Eigen::Vector3d from = world.start_position;
  double from_yaw = world.start_yaw;
  auto iq = database.Prepare("SELECT iteration, x, y, z, yaw FROM iterations ORDER BY iteration");
  size_t next = 12;  // after the take-off turn
  int edges = 0;
  size_t in_flight = 0;
  while (iq.Step()) {
    const int it = static_cast<int>(iq.Int64(0));
    const Eigen::Vector3d to(iq.Double(1), iq.Double(2), iq.Double(3));
    const double turn = std::remainder(iq.Double(4) - from_yaw, 2 * M_PI);
    const double duration = std::max((to - from).norm() / 0.25, std::abs(turn) / 0.5);
    int expected = 0;  // in-flight frames: k / rate < duration - 1 ms
    while ((expected + 1) / rate < duration - 1e-3) ++expected;
    const double start = frames[next - 1].t;
    for (int k = 1; k <= expected; ++k, ++next) {
      ASSERT_LT(next, frames.size());
      EXPECT_EQ(frames[next].iteration, it);
      EXPECT_NEAR(frames[next].t, start + k / rate, 1e-6);
      const double s = (k / rate) / duration;
      EXPECT_LT((frames[next].p - (from + s * (to - from))).norm(), 1e-5) << it << " " << k;
    }
    ASSERT_LT(next, frames.size());
    EXPECT_EQ(frames[next].iteration, it);  // the reached node
    EXPECT_NEAR(frames[next].t, start + duration, 1e-5);
    EXPECT_LT((frames[next].p - to).norm(), 1e-5);
    ++next;
    in_flight += static_cast<size_t>(expected);
    ++edges;
    from = to;
    from_yaw = iq.Double(4);
  }
  EXPECT_EQ(edges, 8);
  EXPECT_EQ(next, frames.size());
  EXPECT_GT(in_flight, 8U);  // edges of up to 1 m take up to 4 s at 0.25 m/s

  ExpectOfflineChainReproducesTheLoop(run);
}

// Every file under `dir` (relative name → sha256).
std::map<std::string, std::string> FileHashes(const fs::path& dir) {
  std::map<std::string, std::string> hashes;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) hashes[fs::relative(e.path(), dir).string()] = Sha256File(e.path());
  }
  return hashes;
}

// The voxel history without the stage run that recorded it, in recording order.
std::string VoxelHistory(const fs::path& run) {
  db::Database database = db::Database::Open(run / "run.db");
  std::string rows;
  auto q = database.Prepare(
      "SELECT frame, iteration, key_x, key_y, key_z, coalesce(observed_class, -1),"
      " coalesce(observed_conf, -1), coalesce(fused_class, -1), coalesce(fused_conf, -1), visits,"
      " occupancy FROM voxel_updates ORDER BY id");
  while (q.Step()) {
    rows += q.Text(0);
    for (int c = 1; c < 11; ++c) {
      rows += ' ';
      rows += std::to_string(q.Double(c));
    }
    rows += "\n";
  }
  return rows;
}

// --publish-map: the loop's map, snapshots, map-state log and voxel history are byte for byte
// what segment, annotate and fuse make of the flight; the stages after fuse and the audit work
// from it alone, and a fuse run later takes the map over.
TEST(Explore, PublishedMapIsTheOfflineChains) {
  TempDir dir;
  const fs::path loop = dir / "loop";
  const fs::path chain = dir / "chain";
  ASSERT_EQ(RunStage("semexp-explore", SmallArgs(loop) +
                                           " --sense-in-flight true --sense-rate 2 "
                                           "--publish-map true --snapshot-every 3")
                .exit_code,
            0);
  EXPECT_FALSE(fs::exists(loop / "segmentation"));
  EXPECT_FALSE(fs::exists(loop / "clouds"));
  ASSERT_TRUE(fs::exists(loop / "map" / "changes.log"));
  fs::copy(loop, chain, fs::copy_options::recursive);
  fs::remove_all(chain / "map");  // but the loop's own map, which fuse keeps
  fs::create_directories(chain / "map");
  fs::copy_file(loop / "map" / "explore_final.ot", chain / "map" / "explore_final.ot");
  {
    db::Database database = db::Database::Open(chain / "run.db");
    database.Exec("DELETE FROM voxel_updates");
  }
  const std::string in_chain = "--quiet --run " + chain.string();
  for (const char* stage : {"semexp-segment", "semexp-annotate"}) {
    ASSERT_EQ(RunStage(stage, in_chain).exit_code, 0) << stage;
  }
  ASSERT_EQ(RunStage("semexp-fuse", in_chain + " --snapshot-every 3").exit_code, 0);
  std::map<std::string, std::string> published = FileHashes(loop / "map");
  std::map<std::string, std::string> fused = FileHashes(chain / "map");
  EXPECT_EQ(published, fused);
  EXPECT_EQ(published.count("snapshots/iter_0003.ot"), 1U);
  EXPECT_EQ(published.count("snapshots/iter_0008.ot"), 1U);  // the last iteration
  EXPECT_EQ(published.count("snapshots/iter_0004.ot"), 0U);
  const std::string history = VoxelHistory(loop);
  EXPECT_GT(CountLines(history), 1000);
  EXPECT_EQ(history, VoxelHistory(chain));

  const std::string in_loop = "--quiet --run " + loop.string();
  const CommandResult verify = RunStage("semexp-replay", in_loop + " --mode verify");
  EXPECT_EQ(verify.exit_code, 0) << verify.err;
  ASSERT_EQ(RunStage("semexp-metrics", in_loop).exit_code, 0);
  ASSERT_EQ(RunStage("semexp-metrics", in_chain).exit_code, 0);
  EXPECT_EQ(ReadText(loop / "metrics" / "iterations.csv"),
            ReadText(chain / "metrics" / "iterations.csv"));
  // The audit names the stage run that recorded the history and its fusion.
  const CommandResult flips = RunStage("semexp-audit", "--run " + loop.string() + " flips");
  ASSERT_EQ(flips.exit_code, 0) << flips.err;
  EXPECT_NE(flips.out.find(" max\n"), std::string::npos) << flips.out;
  EXPECT_EQ(flips.out.find("unknown"), std::string::npos) << flips.out;

  // A later explore without --publish-map leaves no map stage for a new flight's audit.
  ASSERT_EQ(RunStage("semexp-explore", SmallArgs(loop, 2)).exit_code, 0);
  const CommandResult stale = RunStage("semexp-audit", "--run " + loop.string() + " flips");
  EXPECT_EQ(stale.exit_code, 1);
  EXPECT_NE(stale.err.find("never fused"), std::string::npos) << stale.err;
}

// --map-fusion bayes under a max loop: the flight and the loop's map are the max run's (planned
// on the loop's map, even by a semantic utility), the published map is what fuse --fusion bayes
// makes of that flight, and verify refuses a map that is not the loop's.
TEST(Explore, MapFusionPublishesTheSameFlightFusedOtherwise) {
  TempDir dir;
  const fs::path max_run = dir / "max";
  const fs::path bayes_run = dir / "bayes";
  const fs::path chain = dir / "chain";
  const std::string flags = " --utility svoi --sense-in-flight true --sense-rate 2 --publish-map true";
  ASSERT_EQ(RunStage("semexp-explore", SmallArgs(max_run) + flags).exit_code, 0);
  const CommandResult bayes =
      RunStage("semexp-explore", SmallArgs(bayes_run) + flags + " --map-fusion bayes");
  ASSERT_EQ(bayes.exit_code, 0) << bayes.err;
  EXPECT_EQ(PlannerLog(max_run), PlannerLog(bayes_run));
  EXPECT_EQ(FileHashes(max_run / "flight"), FileHashes(bayes_run / "flight"));
  EXPECT_EQ(ReadText(max_run / "map" / "explore_final.ot"),
            ReadText(bayes_run / "map" / "explore_final.ot"));
  EXPECT_NE(ReadText(max_run / "map" / "map.ot"), ReadText(bayes_run / "map" / "map.ot"));

  fs::copy(bayes_run, chain, fs::copy_options::recursive);
  fs::remove_all(chain / "map");
  fs::create_directories(chain / "map");
  fs::copy_file(bayes_run / "map" / "explore_final.ot", chain / "map" / "explore_final.ot");
  const std::string in_chain = "--quiet --run " + chain.string();
  for (const char* stage : {"semexp-segment", "semexp-annotate"}) {
    ASSERT_EQ(RunStage(stage, in_chain).exit_code, 0) << stage;
  }
  ASSERT_EQ(RunStage("semexp-fuse", in_chain + " --fusion bayes").exit_code, 0);
  EXPECT_EQ(FileHashes(bayes_run / "map"), FileHashes(chain / "map"));
  EXPECT_EQ(VoxelHistory(bayes_run), VoxelHistory(chain));

  const std::string in_bayes = "--quiet --run " + bayes_run.string();
  const CommandResult verify = RunStage("semexp-replay", in_bayes + " --mode verify");
  EXPECT_EQ(verify.exit_code, 1);
  EXPECT_NE(verify.err.find("changes.log: header: fused with other map options"),
            std::string::npos)
      << verify.err;
  EXPECT_EQ(RunStage("semexp-metrics", in_bayes).exit_code, 0);
  const CommandResult flips = RunStage("semexp-audit", "--run " + bayes_run.string() + " flips");
  ASSERT_EQ(flips.exit_code, 0) << flips.err;
  EXPECT_NE(flips.out.find(" bayes\n"), std::string::npos) << flips.out;

  const CommandResult alone = RunStage(
      "semexp-explore", SmallArgs(dir / "refused") + " --map-fusion bayes");
  EXPECT_EQ(alone.exit_code, 2);
  EXPECT_NE(alone.err.find("--map-fusion: needs --publish-map true"), std::string::npos)
      << alone.err;
}

// The take-off turn at several heights: level j at (0.2 j, -0.2 j) from the start, from 0.05 m
// up to the start's height in equal steps; planning starts at the last level, and replay knows.
TEST(Explore, TakeOffTurnAtFourHeights) {
  TempDir dir;
  const fs::path run = dir / "run";
  ASSERT_EQ(RunStage("semexp-explore", "--quiet --world " + World("simple_room") +
                                           " --iterations 3 --width 160 --height 120"
                                           " --spin-levels 4 --spin-steps 3 --run " +
                                           run.string())
                .exit_code,
            0);
  const world::World world = world::LoadWorld(World("simple_room"));
  const Eigen::Vector3d s = world.start_position;
  db::Database database = db::Database::Open(run / "run.db");
  auto q = database.Prepare(
      "SELECT tx, ty, tz FROM frames WHERE iteration = 0 ORDER BY CAST(timestamp AS REAL)");
  for (int j = 0; j < 4; ++j) {
    const Eigen::Vector3d level(s.x() + 0.2 * j, s.y() - 0.2 * j, 0.05 + j * (s.z() - 0.05) / 3);
    for (int k = 0; k < 3; ++k) {
      ASSERT_TRUE(q.Step());
      EXPECT_LT((Eigen::Vector3d(q.Double(0), q.Double(1), q.Double(2)) - level).norm(), 1e-5)
          << j << " " << k;
    }
  }
  EXPECT_FALSE(q.Step());
  // The first edge starts at the last level: at most one extension range (1 m) from it.
  auto first = database.Prepare("SELECT x, y, z FROM iterations WHERE iteration = 1");
  ASSERT_TRUE(first.Step());
  const Eigen::Vector3d last_level(s.x() + 0.6, s.y() - 0.6, s.z());
  EXPECT_LE((Eigen::Vector3d(first.Double(0), first.Double(1), first.Double(2)) - last_level).norm(),
            1.0 + 1e-9);
  ExpectOfflineChainReproducesTheLoop(run);
  // A level outside the world's bounds is refused before any frame.
  const CommandResult bad = RunStage("semexp-explore", "--quiet --world " + World("simple_room") +
                                                           " --iterations 1 --spin-levels 4"
                                                           " --spin-shift 50 --run " +
                                                           (dir / "bad").string());
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("bounds: a take-off view lies outside"), std::string::npos) << bad.err;
}

// --compat seed-code turns on each of the authors' code's behaviours, each also its own option.
TEST(ExploreOptions, SeedCodeTurnsOnEveryBehaviourOfTheAuthorsCode) {
  stages::ExploreOptions plain;
  plain.world = World("simple_room");
  stages::ExploreOptions seed = plain;
  seed.compat = map::Compat::kSeedCode;
  plain.Check();
  seed.Check();
  EXPECT_FALSE(plain.utility_params.seed_code);
  EXPECT_EQ(plain.view.plane_margin, 0);
  EXPECT_EQ(plain.planner.collision_overshoot, 0);
  EXPECT_FALSE(plain.integrator.visits_reset);
  EXPECT_FALSE(plain.interest_rb_swap);
  EXPECT_EQ(plain.integrator.carve_range, 5);
  EXPECT_TRUE(seed.utility_params.seed_code);
  EXPECT_DOUBLE_EQ(seed.view.plane_margin, 0.70711 * 0.15);
  EXPECT_EQ(seed.planner.collision_overshoot, 0.5);
  EXPECT_TRUE(seed.integrator.visits_reset);
  EXPECT_TRUE(seed.interest_rb_swap);
  EXPECT_EQ(plain.spin_levels, 1);
  EXPECT_EQ(seed.spin_levels, 4);
  EXPECT_EQ(seed.integrator.carve_range, 3);
  EXPECT_FALSE(seed.integrator.carve_far_points);
  // The swapped colours leave sofa and vase recognisable, whatever S is.
  const LabelSet labels = LabelSet::LoadNamed("ade20k150");
  stages::ResolveInterest(seed, labels);
  EXPECT_EQ(seed.utility_params.matchable_labels,
            (std::vector<uint8_t>{static_cast<uint8_t>(*labels.Find("sofa") + 1),
                                  static_cast<uint8_t>(*labels.Find("vase") + 1)}));
  stages::ResolveInterest(plain, labels);
  EXPECT_TRUE(plain.utility_params.matchable_labels.empty());
}

// Replay re-reads the options explore recorded strictly: a record without an option explore
// declares, or with one it does not, is refused naming run.db and the stage run.
TEST(Explore, ReplayRefusesARecordThatIsNotExploresOptions) {
  TempDir dir;
  const fs::path run = dir / "run";
  ASSERT_EQ(RunStage("semexp-explore", SmallArgs(run)).exit_code, 0);
  const int64_t id = testing::QueryInt(run, "SELECT id FROM stage_runs WHERE stage = 'explore'");
  const std::string where =
      (run / "run.db").string() + ": stage_runs " + std::to_string(id) + " options_json: ";
  auto edit = [&](const std::string& json) {
    db::Database database = db::Database::Open(run / "run.db");
    database.Exec("UPDATE stage_runs SET options_json = " + json + " WHERE stage = 'explore'");
  };
  const std::string replay = "--quiet --mode verify --run " + run.string();

  edit("json_remove(options_json, '$.utility')");
  CommandResult r = RunStage("semexp-replay", replay);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "semexp-replay: error: " + where + "missing option --utility\n");

  edit("json_set(options_json, '$.utility', 'volumetric', '$.gain-radius', '5')");
  r = RunStage("semexp-replay", replay);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "semexp-replay: error: " + where + "unknown option --gain-radius (renamed?)\n");

  // An option explore gained later: a record from before it parses as it ran (map-fusion loop),
  // so replay gets as far as the map this run never fused.
  edit("json_remove(json_remove(options_json, '$.gain-radius'), '$.map-fusion')");
  r = RunStage("semexp-replay", replay);
  EXPECT_NE(r.err.find("map/changes.log: not found"), std::string::npos) << r.err;
}

TEST(Explore, BadInputIsRefusedBeforeAnyWork) {
  TempDir dir;
  const std::string base = "--quiet --world " + World("simple_room") + " --iterations 2 --run ";
  CommandResult r =
      RunStage("semexp-explore", base + (dir / "a").string() + " --utility curiosity");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--utility: unknown utility 'curiosity'"), std::string::npos) << r.err;
  r = RunStage("semexp-explore", base + (dir / "a").string() + " --evaluator fast");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--evaluator: fast not in {raycast,exhaustive}"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir / "a" / "flight"));
  r = RunStage("semexp-explore",
               base + (dir / "b").string() + " --utility svoi --interest person,unicorn");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("unicorn"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "b" / "flight"));

  std::string world = ReadText(World("simple_room"));
  const std::string start = world.substr(world.find("\"start\""));
  const std::string position = start.substr(0, start.find(']') + 1);
  auto with_start = [&](const std::string& replacement) {
    std::string w = world;
    w.replace(w.find(position), position.size(), replacement);
    return w;
  };
  WriteText(dir / "outside.json", with_start("\"start\": {\"position\": [9, 9, 1.2]"));
  r = RunStage("semexp-explore", "--quiet --world " + (dir / "outside.json").string() + " --run " +
                                     (dir / "c").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(CountLines(r.err), 1);
  EXPECT_NE(r.err.find("start.position: the start lies outside bounds"), std::string::npos)
      << r.err;
  // Inside the table of simple_room.
  const world::World room = world::LoadWorld(World("simple_room"));
  const Eigen::Vector3d table = room.objects.back().parts.front().T_W_P.translation();
  WriteText(dir / "inside.json",
            with_start("\"start\": {\"position\": [" + std::to_string(table.x()) + ", " +
                       std::to_string(table.y()) + ", " + std::to_string(table.z()) + "]"));
  r = RunStage("semexp-explore", "--quiet --world " + (dir / "inside.json").string() + " --run " +
                                     (dir / "d").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("start.position: the start lies inside object"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "d" / "flight"));
}

double Coverage(const fs::path& run, const std::string& world_name) {
  const auto tree = io::ReadSemanticTree(run / "map" / "explore_final.ot");
  return metrics::CountVoxels(*tree, world::LoadWorld(World(world_name)).bounds).coverage();
}

// The paper's experiment with the defaults: 120 iterations of every utility.
class PaperHouse : public ::testing::TestWithParam<const char*> {};

TEST_P(PaperHouse, CompletesTheExperiment) {
  TempDir dir;
  const fs::path run = dir / "run";
  const CommandResult r =
      RunStage("semexp-explore", "--quiet --world " + World("paper_house") + " --utility " +
                                     GetParam() + " --run " + run.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Count(run, "SELECT max(iteration) FROM iterations"), 120);
  const double coverage = Coverage(run, "paper_house");
  std::printf("[ %s ] coverage %.3f after 120 iterations\n", GetParam(), coverage);
  if (std::string(GetParam()) == "volumetric") {
    EXPECT_GE(coverage, 0.85);
  }
  EXPECT_GT(coverage, 0.3);
}

INSTANTIATE_TEST_SUITE_P(Utilities, PaperHouse,
                         ::testing::Values("volumetric", "pure_entropy", "average_entropy",
                                           "occlusion_aware", "unobserved_voxels", "svv", "svoi",
                                           "svoi_person"));

TEST(Explore, AnUntunedHouseIsExploredToo) {
  TempDir dir;
  const fs::path run = dir / "run";
  const CommandResult r = RunStage("semexp-explore", "--quiet --world " + World("office_house") +
                                                         " --iterations 60 --run " + run.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Count(run, "SELECT max(iteration) FROM iterations"), 60);
  const double coverage = Coverage(run, "office_house");
  std::printf("[ office_house ] coverage %.3f after 60 iterations\n", coverage);
  EXPECT_GE(coverage, 0.5);
  EXPECT_GT(Count(run, "SELECT count(DISTINCT round(x, 0) || ',' || round(y, 0)) FROM iterations"),
            10);
}

}  // namespace
}  // namespace semexp

namespace semexp {
namespace {

// Exhaustive (nbvplanner's) and raycast (ours) pick the same best view of the candidate sets the
// planner recorded on paper-house map states (the map after iteration k, the candidates of k+1).
TEST(Explore, EvaluatorsAgreeOnRecordedPaperHouseStates) {
  TempDir dir;
  const fs::path run = dir / "run";
  ASSERT_EQ(RunStage("semexp-explore", "--quiet --world " + World("paper_house") +
                                           " --iterations 24 --run " + run.string())
                .exit_code,
            0);
  const std::string quiet = "--quiet --run " + run.string();
  ASSERT_EQ(RunStage("semexp-segment", quiet).exit_code, 0);
  ASSERT_EQ(RunStage("semexp-annotate", quiet).exit_code, 0);
  ASSERT_EQ(RunStage("semexp-fuse", quiet + " --snapshot-every 4").exit_code, 0);
  const world::World house = world::LoadWorld(World("paper_house"));
  const LabelSet labels = LabelSet::LoadNamed("ade20k150");
  db::Database database = db::Database::Open(run / "run.db");
  int agree = 0;
  int total = 0;
  for (int k = 4; k < 24; k += 4) {
    char name[32];
    std::snprintf(name, sizeof(name), "iter_%04d.ot", k);
    const auto tree = io::ReadSemanticTree(run / "map" / "snapshots" / name);
    std::vector<planner::View> views;
    auto q =
        database.Prepare("SELECT x, y, z, yaw FROM candidates WHERE iteration = ? AND node > 0");
    q.BindAll(k + 1);
    while (q.Step()) views.push_back({{q.Double(0), q.Double(1), q.Double(2)}, q.Double(3)});
    ASSERT_GE(views.size(), 10U);
    const planner::Visibility raycast(*tree, house.bounds, planner::ViewModel{},
                                      planner::Evaluator::kRaycast);
    std::vector<planner::VisibleSet> exhaustive;
    std::vector<planner::VisibleSet> fast;
    for (const auto& v : views) {
      exhaustive.push_back(
          planner::VisibleExhaustive(*tree, house.bounds, planner::ViewModel{}, v));
      fast.push_back(raycast.Visible(v));
    }
    for (const char* name_u : {"volumetric", "pure_entropy", "svv", "svoi", "unobserved_voxels"}) {
      const planner::UtilityParams params = planner::MakeUtilityParams(name_u, {}, labels);
      const planner::Utility u = planner::UtilityFromName(name_u);
      size_t best_e = 0;
      size_t best_r = 0;
      for (size_t i = 0; i < views.size(); ++i) {
        const double res = tree->getResolution();
        if (planner::Gain(u, exhaustive[i], params, res) >
            planner::Gain(u, exhaustive[best_e], params, res))
          best_e = i;
        if (planner::Gain(u, fast[i], params, res) > planner::Gain(u, fast[best_r], params, res))
          best_r = i;
      }
      agree += best_e == best_r ? 1 : 0;
      ++total;
    }
  }
  std::printf("[ agreement ] %d of %d (state, utility) pairs pick the same best view\n", agree,
              total);
  EXPECT_GE(static_cast<double>(agree) / total, 0.9);
}

}  // namespace
}  // namespace semexp
