// The report's map viewer in headless Chromium with WebGL (SwiftShader): the page loads without
// console errors, draws the map in the classes' colours, the iteration slider draws the map the
// map-state log gives for that iteration, and a click shows the voxel's rows of run.db.
#include <gtest/gtest.h>

#include <map>
#include <regex>
#include <set>

#include "pipeline/core/labels.h"
#include "pipeline/db/database.h"
#include "pipeline/db/voxel_updates.h"
#include "pipeline/io/flight.h"
#include "pipeline/io/image_io.h"
#include "pipeline/stages/run_map_states.h"
#include "tests/support/run_command.h"
#include "tests/support/stage_test.h"

namespace semexp {
namespace {

namespace fs = std::filesystem;
using testing::CommandResult;
using testing::ReadText;
using testing::RunStage;
using testing::TempDir;

// An explored run with its map published as it flies, then metrics and render (viewer data).
void MakeRun(const fs::path& run, const std::string& utility) {
  const CommandResult explore = RunStage(
      "semexp-explore", "--quiet --world " + testing::WorldFile("simple_room") +
                            " --iterations 6 --width 160 --height 120 --sense-in-flight true"
                            " --sense-rate 2 --publish-map true --utility " + utility +
                            " --run " + run.string());
  ASSERT_EQ(explore.exit_code, 0) << explore.err;
  for (const char* stage : {"semexp-metrics", "semexp-render"}) {
    const std::string extra = std::string(stage) == "semexp-render" ? " --width 160 --height 120" : "";
    const CommandResult r = RunStage(stage, "--quiet --progress never --run " + run.string() + extra);
    ASSERT_EQ(r.exit_code, 0) << stage << ": " << r.err;
  }
}

// Occupied voxels of the map after `iteration`, from the map-state log (pruned nodes counted as
// the voxels they stand for).
uint64_t OccupiedAfter(const fs::path& run, int iteration) {
  const io::Flight flight = io::ReadFlight(run / "flight");
  stages::RunMapStates states(run, flight);
  const map::SemanticOcTree& tree = states.AdvanceThrough(iteration);
  uint64_t n = 0;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const uint64_t side = uint64_t{1} << (tree.getTreeDepth() - it.getDepth());
    n += side * side * side;
  }
  return n;
}

struct Page {
  std::string dom;
  std::string console;  // the page's console messages (Chromium's log)
};

Page Open(const fs::path& page, const std::string& hash, const fs::path& screenshot = {}) {
  TempDir profile;
  const std::string chromium =
      "chromium --headless --no-sandbox --use-gl=swiftshader --enable-unsafe-swiftshader "
      "--enable-logging=stderr --v=0 --hide-scrollbars --window-size=1000,800 "
      "--virtual-time-budget=20000 --user-data-dir=" + profile.path().string() + " ";
  const std::string url = "'file://" + fs::absolute(page).string() + "#" + hash + "'";
  const fs::path dom = profile / "dom.html";
  const fs::path log = profile / "log.txt";
  const std::string what = screenshot.empty() ? "--dump-dom " : "--screenshot=" + screenshot.string() + " ";
  const int status = std::system((chromium + what + url + " >" + dom.string() + " 2>" + log.string()).c_str());
  EXPECT_EQ(status, 0);
  Page p;
  p.dom = fs::exists(dom) ? ReadText(dom) : "";
  std::istringstream lines(ReadText(log));
  for (std::string line; std::getline(lines, line);) {
    // Driver performance notes (SwiftShader's ReadPixels stall) are not the page's messages.
    if (line.find(":CONSOLE") != std::string::npos && line.find("GL Driver Message") == std::string::npos) {
      p.console += line + "\n";
    }
  }
  return p;
}

std::string Element(const std::string& dom, const std::string& id) {
  const std::regex re("id=\"" + id + "\"[^>]*>([^<]*)<");
  std::smatch m;
  return std::regex_search(dom, m, re) ? m[1].str() : "";
}

TEST(Viewer, DrawsIterationsAndShowsAVoxelsHistoryInChromium) {
  TempDir dir;
  MakeRun(dir / "svoi", "svoi");
  MakeRun(dir / "vol", "volumetric");
  ASSERT_TRUE(fs::exists(dir / "svoi" / "figures" / "viewer_map.js"));
  const fs::path report = dir / "report";
  const CommandResult r = RunStage("semexp-report", "--quiet --out " + report.string() + " " +
                                                        (dir / "svoi").string() + " " +
                                                        (dir / "vol").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path page = report / "viewer" / "index.html";
  ASSERT_TRUE(fs::exists(page));
  EXPECT_NE(ReadText(report / "index.html").find("href=\"viewer/index.html\""), std::string::npos);

  // The slider at iteration 2 and at the last: the log's occupied voxels.
  for (const int iteration : {2, 6}) {
    const Page p = Open(page, "left=svoi_seed1&iteration=" + std::to_string(iteration));
    EXPECT_EQ(Element(p.dom, "status"), "ready") << p.console;
    EXPECT_EQ(p.console, "");
    EXPECT_EQ(Element(p.dom, "drawn-count"), std::to_string(OccupiedAfter(dir / "svoi", iteration)))
        << "iteration " << iteration;
  }
  // Side by side: both runs' counts.
  const Page both = Open(page, "left=svoi_seed1&right=volumetric_seed1");
  EXPECT_EQ(Element(both.dom, "drawn-count"),
            std::to_string(OccupiedAfter(dir / "svoi", 6)) + " | " +
                std::to_string(OccupiedAfter(dir / "vol", 6)));

  // A click at the canvas centre: the history of the voxel drawn there, row for row run.db's.
  const Page clicked = Open(page, "left=svoi_seed1&pick=center");
  std::smatch key;
  const std::string heading = Element(clicked.dom, "picked-key");
  ASSERT_TRUE(std::regex_search(heading, key, std::regex("voxel (\\d+),(\\d+),(\\d+) of svoi_seed1")))
      << heading;
  db::Database database = db::Database::Open(dir / "svoi" / "run.db");
  const std::vector<db::VoxelHistoryRow> rows = db::ReadVoxelHistoryRows(
      database, {std::stoi(key[1]), std::stoi(key[2]), std::stoi(key[3])});
  ASSERT_FALSE(rows.empty());
  EXPECT_NE(heading.find(": " + std::to_string(rows.size()) + " updates"), std::string::npos) << heading;
  const LabelSet labels = LabelSet::LoadNamed("ade20k150");
  const size_t table = clicked.dom.find("id=\"history-table\"");
  ASSERT_NE(table, std::string::npos);
  size_t at = table;
  for (const db::VoxelHistoryRow& row : rows) {
    const std::string fused = row.update.fused_class ? labels.at(*row.update.fused_class).name : "–";
    at = clicked.dom.find("<td>" + std::to_string(row.iteration) + "</td>", at);
    ASSERT_NE(at, std::string::npos) << "iteration " << row.iteration;
    at = clicked.dom.find("<td>" + fused + "</td>", at);
    ASSERT_NE(at, std::string::npos) << "fused " << fused;
  }

  // Unlit, the screenshot's pixels are the classes' colours: at least five of them.
  const fs::path shot = dir / "viewer.png";
  Open(page, "left=svoi_seed1&lighting=flat", shot);
  const ImageU8 image = io::ReadPngRgb(shot);
  std::map<Rgb, int> pixels;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      ++pixels[{image.at(x, y, 0), image.at(x, y, 1), image.at(x, y, 2)}];
    }
  }
  std::set<std::string> drawn;
  for (const LabelClass& c : labels.classes()) {
    const auto it = pixels.find(c.color);
    if (it != pixels.end() && it->second >= 20) drawn.insert(c.name);
  }
  EXPECT_GE(drawn.size(), 5u) << "classes drawn: " << drawn.size();
}

}  // namespace
}  // namespace semexp
