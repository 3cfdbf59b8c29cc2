// semexp-render end to end on a tiny explored run: explore → segment → annotate
// → fuse with snapshots → render; sizes, content, one figure per snapshot,
// determinism, bad input.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "pipeline/core/fs.h"
#include "pipeline/core/image.h"
#include "pipeline/db/database.h"
#include "pipeline/io/image_io.h"
#include "tests/support/run_command.h"

namespace semexp {
namespace {

using testing::CommandResult;
using testing::RunStage;
using testing::TempDir;

class RenderStage : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    const std::string quiet = "--quiet --run " + Run().string();
    const CommandResult explore =
        RunStage("semexp-explore", quiet + " --world " + std::string(SEMEXP_SOURCE_DIR) +
                                       "/data/worlds/simple_room.json --iterations 4 "
                                       "--width 160 --height 120");
    ASSERT_EQ(explore.exit_code, 0) << explore.err;
    ASSERT_EQ(RunStage("semexp-segment", quiet).exit_code, 0);
    ASSERT_EQ(RunStage("semexp-annotate", quiet).exit_code, 0);
    ASSERT_EQ(RunStage("semexp-fuse", quiet + " --snapshot-every 2").exit_code, 0);
    const CommandResult render = RunStage("semexp-render", quiet + " --width 320 --height 240");
    ASSERT_EQ(render.exit_code, 0) << render.err;
  }
  static void TearDownTestSuite() { delete dir_; }
  static fs::path Run() { return *dir_ / "run"; }
  static TempDir* dir_;
};
TempDir* RenderStage::dir_ = nullptr;

std::set<std::string> Names(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

TEST_F(RenderStage, MapFigureHasTheSizeAndShowsTheMap) {
  const ImageU8 image = io::ReadPngRgb(Run() / "figures" / "map.png");
  ASSERT_EQ(image.width, 320);
  ASSERT_EQ(image.height, 240);
  size_t coloured = 0;
  size_t dark = 0;
  size_t red = 0;
  for (size_t i = 0; i < image.data.size(); i += 3) {
    const int r = image.data[i];
    const int g = image.data[i + 1];
    const int b = image.data[i + 2];
    coloured += r == 255 && g == 255 && b == 255 ? 0 : 1;
    dark += r < 40 && g < 40 && b < 40 ? 1 : 0;  // the flown path
    red += r > 150 && g < 60 && b < 60 ? 1 : 0;  // viewpoint arrows
  }
  const size_t pixels = image.data.size() / 3;
  EXPECT_GT(coloured, pixels / 5) << coloured << " of " << pixels;
  EXPECT_LT(coloured, pixels * 19 / 20);  // framed with a white margin
  EXPECT_GT(dark + red, 0U);
}

TEST_F(RenderStage, OneFigurePerSnapshot) {
  std::set<std::string> want = {"map.png"};
  for (const std::string& name : Names(Run() / "map" / "snapshots")) {
    ASSERT_EQ(name.size(), 12U) << name;  // iter_NNNN.ot
    want.insert("snapshot_" + name.substr(0, 9) + ".png");
  }
  EXPECT_GE(want.size(), 3U);  // --snapshot-every 2 over 4 iterations
  EXPECT_EQ(Names(Run() / "figures"), want);
  for (const std::string& name : want) {
    const ImageU8 image = io::ReadPngRgb(Run() / "figures" / name);
    EXPECT_EQ(image.width, 320) << name;
    EXPECT_EQ(image.height, 240) << name;
  }
  db::Database database = db::Database::Open(Run() / "run.db");
  auto q = database.Prepare(
      "SELECT count(*) FROM artifacts WHERE role = 'out' AND stage_run_id ="
      " (SELECT max(id) FROM stage_runs WHERE stage = 'render' AND status = "
      "'ok')");
  ASSERT_TRUE(q.Step());
  EXPECT_EQ(q.Int64(0), static_cast<int64_t>(want.size()));
}

TEST_F(RenderStage, RerunGivesIdenticalBytesAndTopViewDiffers) {
  const std::string before = Sha256File(Run() / "figures" / "map.png");
  const std::string quiet = "--quiet --run " + Run().string();
  ASSERT_EQ(RunStage("semexp-render", quiet + " --width 320 --height 240").exit_code, 0);
  EXPECT_EQ(Sha256File(Run() / "figures" / "map.png"), before);
  ASSERT_EQ(RunStage("semexp-render", quiet + " --width 320 --height 240 --view top").exit_code, 0);
  EXPECT_NE(Sha256File(Run() / "figures" / "map.png"), before);
  ASSERT_EQ(RunStage("semexp-render", quiet + " --width 320 --height 240").exit_code, 0);
  EXPECT_EQ(Sha256File(Run() / "figures" / "map.png"), before);
}

TEST(RenderStageErrors, MissingMapIsOneLineError) {
  TempDir dir;
  const fs::path run = dir / "run";
  fs::create_directories(run);
  const CommandResult r = RunStage("semexp-render", "--run " + run.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(testing::CountLines(r.err), 1) << r.err;
  EXPECT_NE(
      r.err.find((run / "map" / "map.ot").string() + ": cannot open map (run semexp-fuse first)"),
      std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(run / "figures"));
  const CommandResult bad = RunStage("semexp-render", "--run " + run.string() + " --width 3");
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
}

}  // namespace
}  // namespace semexp
