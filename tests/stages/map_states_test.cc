// The map-state log end to end: semexp-fuse writes RUN/map/changes.log, and the map it rebuilds
// after every iteration of a paper-house run equals re-fusing the clouds, leaf for leaf, for max
// and Bayes fusion; replay and metrics then need no clouds; a damaged log is an error, never a
// silent re-fuse.
#include <gtest/gtest.h>

#include <string>

#include "pipeline/cloud/cloud.h"
#include "pipeline/core/fs.h"
#include "pipeline/core/labels.h"
#include "pipeline/db/database.h"
#include "pipeline/io/flight.h"
#include "pipeline/io/map_io.h"
#include "pipeline/io/map_log.h"
#include "pipeline/io/pcd.h"
#include "pipeline/map/integrator.h"
#include "tests/support/run_command.h"
#include "tests/support/stage_test.h"

namespace semexp {
namespace {

using testing::RunStage;
using testing::TempDir;

// Leaves of two trees, in iteration order, equal in key, depth and every field; the first
// difference is reported.
void ExpectSameLeaves(const map::SemanticOcTree& a, const map::SemanticOcTree& b,
                      const std::string& where) {
  ASSERT_EQ(a.getNumLeafNodes(), b.getNumLeafNodes()) << where;
  auto ia = a.begin_leafs();
  auto ib = b.begin_leafs();
  size_t n = 0;
  for (; ia != a.end_leafs() && ib != b.end_leafs(); ++ia, ++ib, ++n) {
    ASSERT_EQ(ia.getKey(), ib.getKey()) << where << ", leaf " << n;
    ASSERT_EQ(ia.getDepth(), ib.getDepth()) << where << ", leaf " << n;
    ASSERT_EQ(ia->getLogOdds(), ib->getLogOdds()) << where << ", leaf " << n;
    ASSERT_EQ(ia->label, ib->label) << where << ", leaf " << n;
    ASSERT_EQ(ia->visits, ib->visits) << where << ", leaf " << n;
    ASSERT_EQ(ia->confidence, ib->confidence) << where << ", leaf " << n;
    const map::TopK* ta = a.FindTopK(*ia);
    const map::TopK* tb = b.FindTopK(*ib);
    ASSERT_EQ(ta == nullptr, tb == nullptr) << where << ", leaf " << n;
    if (ta != nullptr) {
      ASSERT_EQ(*ta, *tb) << where << ", leaf " << n;
    }
  }
  EXPECT_GT(n, 1000U) << where;
}

// A paper-house exploration, segmented with top-3 and annotated (clouds kept), made once.
const fs::path& PaperHouseRun() {
  static TempDir dir;
  static const fs::path run = [] {
    const fs::path r = dir / "run";
    const std::string common = " --quiet --run " + r.string();
    EXPECT_EQ(RunStage("semexp-explore", "--world " + testing::WorldFile("paper_house") +
                                             " --utility svoi --iterations 15 --seed 3" + common)
                  .exit_code,
              0);
    EXPECT_EQ(RunStage("semexp-segment", "--backend synthetic" + common).exit_code, 0);
    EXPECT_EQ(RunStage("semexp-annotate", common.substr(1)).exit_code, 0);
    return r;
  }();
  return run;
}

class LogAgainstRefusion : public ::testing::TestWithParam<std::string> {};

TEST_P(LogAgainstRefusion, EveryIterationLeafForLeaf) {
  const fs::path run = PaperHouseRun();
  const std::string fusion = GetParam();
  ASSERT_EQ(RunStage("semexp-fuse", "--quiet --fusion " + fusion + " --run " + run.string())
                .exit_code,
            0);
  const io::Flight flight = io::ReadFlight(run / "flight");
  map::IntegratorOptions options;  // semexp-fuse's defaults
  options.fusion = fusion == "bayes" ? map::Fusion::kBayes : map::Fusion::kMax;
  options.num_classes = static_cast<int>(LabelSet::LoadNamed(flight.label_set).size());
  map::SemanticOcTree refused(options.resolution);
  map::Integrator integrator(refused, options);
  io::MapStates states(run / "map" / "changes.log");
  int iterations = 0;
  for (size_t i = 0; i < flight.frames.size(); ++i) {
    integrator.Integrate(io::ReadCloud(io::CloudPath(run, flight.frames[i].timestamp)), nullptr);
    ASSERT_TRUE(states.Next());
    ASSERT_EQ(states.frame().timestamp, flight.frames[i].timestamp);
    if (i + 1 == flight.frames.size() || flight.frames[i + 1].iteration != flight.frames[i].iteration) {
      ExpectSameLeaves(refused, states.tree(),
                       fusion + ", iteration " + std::to_string(flight.frames[i].iteration));
      ++iterations;
    }
  }
  EXPECT_FALSE(states.Next());
  EXPECT_EQ(iterations, 16);  // the take-off turn (iteration 0) and 15 planned iterations
  // The final state is the published map, to the byte.
  const fs::path rebuilt = run / "rebuilt.ot";
  io::WriteSemanticTree(states.tree(), rebuilt);
  EXPECT_EQ(Sha256File(rebuilt), Sha256File(run / "map" / "map.ot"));
}

INSTANTIATE_TEST_SUITE_P(Fusion, LogAgainstRefusion, ::testing::Values("max", "bayes"));

// candidate_scores as text, for comparisons.
std::string Scores(const fs::path& run) {
  db::Database database = db::Database::Open(run / "run.db");
  auto q = database.Prepare(
      "SELECT iteration, node, utility, gain, branch_gain, chosen FROM candidate_scores"
      " ORDER BY iteration, node, utility");
  std::string out;
  while (q.Step()) {
    out += std::to_string(q.Int64(0)) + " " + std::to_string(q.Int64(1)) + " " + q.Text(2) + " " +
           std::to_string(q.Double(3)) + " " + std::to_string(q.Double(4)) + " " +
           std::to_string(q.Int64(5)) + "\n";
  }
  return out;
}

// A small explored, segmented and annotated run of the simple room.
fs::path SmallRun(const fs::path& dir) {
  const fs::path run = dir / "run";
  const std::string common = " --quiet --run " + run.string();
  EXPECT_EQ(RunStage("semexp-explore", "--world " + testing::WorldFile("simple_room") +
                                           " --iterations 8 --width 160 --height 120" + common)
                .exit_code,
            0);
  EXPECT_EQ(RunStage("semexp-segment", common.substr(1)).exit_code, 0);
  return run;
}

TEST(MapStates, ReplayAndMetricsNeedNoClouds) {
  TempDir dir;
  const fs::path run = SmallRun(dir.path());
  const std::string r = " --quiet --run " + run.string();
  ASSERT_EQ(RunStage("semexp-annotate", r.substr(1)).exit_code, 0);
  ASSERT_EQ(RunStage("semexp-fuse", r.substr(1)).exit_code, 0);
  ASSERT_EQ(RunStage("semexp-replay", "--mode counterfactual" + r).exit_code, 0);
  const std::string scores = Scores(run);
  ASSERT_EQ(RunStage("semexp-metrics", r.substr(1)).exit_code, 0);
  const std::string iterations = testing::ReadText(run / "metrics" / "iterations.csv");
  const std::string objects = testing::ReadText(run / "metrics" / "objects.csv");
  ASSERT_FALSE(scores.empty());

  fs::remove_all(run / "clouds");
  EXPECT_EQ(RunStage("semexp-replay", "--mode verify" + r).exit_code, 0);
  EXPECT_EQ(RunStage("semexp-replay", "--mode counterfactual" + r).exit_code, 0);
  EXPECT_EQ(Scores(run), scores);
  EXPECT_EQ(RunStage("semexp-metrics", r.substr(1)).exit_code, 0);
  EXPECT_EQ(testing::ReadText(run / "metrics" / "iterations.csv"), iterations);
  EXPECT_EQ(testing::ReadText(run / "metrics" / "objects.csv"), objects);
}

TEST(MapStates, IntermediatesAreRemovedOnlyWhenAsked) {
  TempDir dir;
  const fs::path run = SmallRun(dir.path());
  const std::string r = " --quiet --run " + run.string();
  ASSERT_EQ(RunStage("semexp-annotate", "--keep-segmentation false" + r).exit_code, 0);
  EXPECT_FALSE(fs::exists(run / "segmentation"));
  EXPECT_TRUE(fs::is_directory(run / "clouds"));
  ASSERT_EQ(RunStage("semexp-fuse", "--keep-clouds false" + r).exit_code, 0);
  EXPECT_FALSE(fs::exists(run / "clouds"));
  EXPECT_TRUE(fs::is_regular_file(run / "map" / "changes.log"));
  EXPECT_EQ(Sha256File(run / "map" / "map.ot"), Sha256File(run / "map" / "explore_final.ot"));
  // A rerun of fuse names what to run first.
  const testing::CommandResult again = RunStage("semexp-fuse", r.substr(1));
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_NE(again.err.find("clouds: not found (run semexp-annotate first)"), std::string::npos)
      << again.err;
}

TEST(MapStates, DamagedOrMissingLogIsAnErrorNamingFileAndFrame) {
  TempDir dir;
  const fs::path run = SmallRun(dir.path());
  const std::string r = " --quiet --run " + run.string();
  ASSERT_EQ(RunStage("semexp-annotate", r.substr(1)).exit_code, 0);
  ASSERT_EQ(RunStage("semexp-fuse", r.substr(1)).exit_code, 0);
  const fs::path log = run / "map" / "changes.log";
  const std::string bytes = testing::ReadText(log);
  testing::WriteText(log, bytes.substr(0, bytes.size() / 2));  // truncated mid-way
  for (const std::string stage : {"semexp-metrics", "semexp-replay"}) {
    const testing::CommandResult res = RunStage(stage, r.substr(1));
    EXPECT_EQ(res.exit_code, 1) << stage;
    EXPECT_NE(res.err.find(log.string() + ": frame "), std::string::npos) << stage << res.err;
    EXPECT_EQ(std::count(res.err.begin(), res.err.end(), '\n'), 1) << stage << res.err;
  }
  fs::remove(log);
  const testing::CommandResult missing = RunStage("semexp-metrics", r.substr(1));
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find(log.string() + ": not found (run semexp-fuse first"),
            std::string::npos)
      << missing.err;
}

}  // namespace
}  // namespace semexp
