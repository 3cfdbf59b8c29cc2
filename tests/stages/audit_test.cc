// semexp-audit end to end. A hand-made flight whose annotated clouds observe three voxels in a
// known sequence from known poses, fused by semexp-fuse: every subcommand's output against the
// max-fusion arithmetic done by hand, and the bad-input cases. Then a small explored run through
// the offline chain.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "pipeline/cloud/cloud.h"
#include "pipeline/io/pcd.h"
#include "pipeline/core/fs.h"
#include "pipeline/core/labels.h"
#include "pipeline/core/pose.h"
#include "pipeline/db/database.h"
#include "pipeline/io/flight.h"
#include "pipeline/io/trajectory.h"
#include "tests/support/run_command.h"

namespace semexp {

using namespace semexp::io;  // the file formats under test
namespace {

using testing::CommandResult;
using testing::CountLines;
using testing::ReadText;
using testing::RunStage;
using testing::TempDir;
using testing::WriteText;
using Rows = std::vector<std::vector<std::string>>;

// Three voxel centres at the default resolution (0.15 m), one above the other 0.6 m apart, so no
// ray towards one passes through another.
const Eigen::Vector3d kA(0.975, 0.525, 0.975);  // key 32774,32771,32774
const Eigen::Vector3d kB(0.975, 0.525, 1.575);  // key 32774,32771,32778
const Eigen::Vector3d kC(0.975, 0.525, 0.375);  // key 32774,32771,32770
const char* kKeyA = "32774,32771,32774";
const char* kKeyB = "32774,32771,32778";
constexpr int kFrames = 8;

// The camera of frame i: 2 m from A at A's height, 20° further round each frame.
Eigen::Vector3d Camera(int i) {
  const double angle = i * 20.0 * M_PI / 180.0;
  return kA + 2.0 * Eigen::Vector3d(std::cos(angle), std::sin(angle), 0);
}

struct Seen {
  Eigen::Vector3d p_W;
  const char* cls;
  float confidence;
};

// What each frame's cloud holds (one point per observation unless said otherwise).
std::vector<std::vector<Seen>> Observations() {
  return {
      {{kA, "chair", 0.8F}, {kB, "table", 0.5F}},
      {{kA, "chair", 0.6F}, {kC, "wall", 0.9F}},
      {{kA, "sofa", 0.9F}},
      {{kA, "sofa", 0.5F}, {kB, "bed", 0.9F}},
      {{kA, "chair", 0.6F}},
      {{kA, "chair", 0.7F}},
      // Two chair points (sum 1.0) outweigh one sofa point (0.7): chair, mean 0.5.
      {{kA, "chair", 0.6F}, {kA, "chair", 0.4F}, {kA, "sofa", 0.7F}},
      {{kB, "bed", 0.4F}},
  };
}

// One row of A's expected history.
struct Step {
  const char* observed;
  float observed_confidence;
  const char* fused;
  float fused_confidence;
  bool flip;
};

// Max fusion by hand (schemas/utilities.md): same class → mean; different → the more confident one × 0.9.
std::vector<Step> ExpectedA() {
  const float f1 = 0.8F;                  // unlabelled: take the observation
  const float f2 = 0.5F * (f1 + 0.6F);    // chair again: mean
  const float f3 = 0.9F * 0.9F;           // sofa 0.9 > 0.7: sofa, discounted
  const float f4 = 0.5F * (f3 + 0.5F);    // sofa again: mean (0.655)
  const float f5 = f4 * 0.9F;             // chair 0.6 < 0.655: sofa stays, discounted
  const float f6 = 0.7F * 0.9F;           // chair 0.7 > 0.5895: chair, discounted
  const float o7 = (0.6F + 0.4F) / 2.0F;  // the frame's aggregated observation
  const float f7 = 0.5F * (f6 + o7);
  return {{"chair", 0.8F, "chair", f1, false}, {"chair", 0.6F, "chair", f2, false},
          {"sofa", 0.9F, "sofa", f3, true},    {"sofa", 0.5F, "sofa", f4, false},
          {"chair", 0.6F, "sofa", f5, false},  {"chair", 0.7F, "chair", f6, true},
          {"chair", o7, "chair", f7, false}};
}

// Occupancy after k hits and no miss (OctoMap log-odds, hit 0.7, clamped at 0.97).
double Occupancy(int k) {
  const double l = std::min(k * std::log(0.7 / 0.3), std::log(0.97 / 0.03));
  return 1.0 / (1.0 + std::exp(-l));
}

const char* kWorld = R"({
  "format": "semexp-world/1", "name": "tiny", "label_set": "ade20k150",
  "bounds": {"min": [-1.5, -1.5, 0], "max": [3.5, 3.0, 2.4]},
  "start": {"position": [0, 0, 1]},
  "objects": [
    {"name": "chair_1", "class": "chair", "parts": [
      {"shape": "box", "size": [0.15, 0.15, 0.15], "position": [0.975, 0.525, 0.975]}]},
    {"name": "bed_1", "class": "bed", "parts": [
      {"shape": "box", "size": [0.15, 0.15, 0.15], "position": [0.975, 0.525, 1.575]}]}
  ]
})";

// Writes RUN/flight (tiny blank images: fuse reads only the poses and the clouds) and
// RUN/clouds; `labelled` false gives every point label 0.
void WriteHandMadeRun(const fs::path& run, bool labelled = true) {
  const LabelSet labels = LabelSet::LoadNamed("ade20k150");
  io::Flight header;
  header.camera.width = 4;
  header.camera.height = 3;
  header.camera.fx = header.camera.fy = 2;
  header.camera.cx = 1.5;
  header.camera.cy = 1;
  header.has_iterations = true;
  io::FlightWriter writer(run / "flight", header);
  const auto observations = Observations();
  for (int i = 0; i < kFrames; ++i) {
    io::FlightFrame frame;
    frame.time = 0.2 * i;
    frame.timestamp = io::FormatTimestamp(frame.time);
    frame.iteration = i / 2;
    frame.T_W_C = CameraFromYaw(Camera(i), M_PI + i * 20.0 * M_PI / 180.0);  // facing A
    writer.AddFrame(frame, ImageU8(4, 3, 3), ImageU16(4, 3), nullptr, nullptr);
    cloud::AnnotatedCloud cloud;
    cloud.T_W_C = frame.T_W_C;
    for (const Seen& s : observations[static_cast<size_t>(i)]) {
      cloud::AnnotatedPoint p;
      p.p_W = s.p_W.cast<float>();
      p.label = labelled ? static_cast<uint32_t>(*labels.Find(s.cls) + 1) : 0;
      p.confidence = labelled ? s.confidence : 0;
      cloud.points.push_back(p);
    }
    fs::create_directories(run / "clouds");
    io::WriteCloud(io::CloudPath(run, frame.timestamp), cloud, labels);
  }
  writer.Finish();
}

// Lines split at commas (no field here needs quoting); the header is row 0.
Rows Csv(const std::string& text) {
  Rows rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::string field;
    std::istringstream cells(line);
    while (std::getline(cells, field, ',')) fields.push_back(field);
    if (!line.empty() && line.back() == ',') fields.emplace_back();
    rows.push_back(fields);
  }
  return rows;
}

size_t Column(const Rows& rows, const std::string& name) {
  for (size_t c = 0; c < rows.at(0).size(); ++c) {
    if (rows[0][c] == name) return c;
  }
  ADD_FAILURE() << "no column " << name;
  return 0;
}

// A failed command: the exit code, nothing on stdout, one line on stderr holding every `part`.
void ExpectFailure(const CommandResult& r, int code, const std::vector<std::string>& parts) {
  EXPECT_EQ(r.exit_code, code) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(CountLines(r.err), 1) << r.err;
  for (const std::string& part : parts) EXPECT_NE(r.err.find(part), std::string::npos) << r.err;
}

class AuditStage : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    WriteHandMadeRun(Run());
    WriteText(*dir_ / "tiny.json", kWorld);
    const CommandResult fuse = RunStage("semexp-fuse", "--quiet --run " + Run().string());
    ASSERT_EQ(fuse.exit_code, 0) << fuse.err;
  }
  static void TearDownTestSuite() { delete dir_; }
  static fs::path Run() { return *dir_ / "run"; }
  static std::string World() { return (*dir_ / "tiny.json").string(); }
  static CommandResult Audit(const std::string& args) {
    return RunStage("semexp-audit", "--quiet --run " + Run().string() + " " + args);
  }
  static TempDir* dir_;
};
TempDir* AuditStage::dir_ = nullptr;

TEST_F(AuditStage, VoxelCsvIsTheObservedSequenceWithTheHandComputedFusion) {
  const CommandResult r = Audit("voxel --at 1.0,0.5,1.0 --format csv");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Rows rows = Csv(r.out);
  ASSERT_EQ(rows[0], (std::vector<std::string>{
                         "frame", "iteration", "camera_x", "camera_y", "camera_z", "distance",
                         "observed_class", "observed_confidence", "fused_class", "fused_confidence",
                         "visits", "occupancy", "flip", "ground_truth"}));
  const std::vector<Step> expected = ExpectedA();
  ASSERT_EQ(rows.size(), expected.size() + 1);  // frame 7 does not see A
  for (size_t i = 0; i < expected.size(); ++i) {
    const std::vector<std::string>& row = rows[i + 1];
    ASSERT_EQ(row.size(), 14U);
    const Step& e = expected[i];
    EXPECT_EQ(row[0], io::FormatTimestamp(0.2 * static_cast<double>(i)));
    EXPECT_EQ(row[1], std::to_string(i / 2));
    // The pose comes from the flight (a hand-made run has no frames rows).
    const Eigen::Vector3d cam = Camera(static_cast<int>(i));
    EXPECT_NEAR(std::stod(row[2]), cam.x(), 1e-4);
    EXPECT_NEAR(std::stod(row[3]), cam.y(), 1e-4);
    EXPECT_NEAR(std::stod(row[4]), cam.z(), 1e-4);
    EXPECT_EQ(row[5], "2.0000");
    EXPECT_EQ(row[6], e.observed);
    EXPECT_EQ(std::stof(row[7]), e.observed_confidence) << i;  // exact: shortest float text
    EXPECT_EQ(row[8], e.fused);
    EXPECT_EQ(std::stof(row[9]), e.fused_confidence) << i;
    EXPECT_EQ(row[10], std::to_string(i + 1));  // visits
    EXPECT_NEAR(std::stod(row[11]), Occupancy(static_cast<int>(i) + 1), 1e-5);
    EXPECT_EQ(row[12], e.flip ? "1" : "0");
    EXPECT_EQ(row[13], "");  // no world
  }
  // --key names the same voxel; the text is the same.
  const CommandResult by_key = Audit(std::string("voxel --key ") + kKeyA + " --format csv");
  ASSERT_EQ(by_key.exit_code, 0) << by_key.err;
  EXPECT_EQ(by_key.out, r.out);
}

TEST_F(AuditStage, VoxelJsonHoldsKeyCentreTruthAndObservations) {
  const CommandResult r =
      Audit(std::string("voxel --key ") + kKeyA + " --format json --world " + World());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["key"], nlohmann::json({32774, 32771, 32774}));
  EXPECT_EQ(j["centre"], nlohmann::json({0.975, 0.525, 0.975}));
  EXPECT_EQ(j["resolution"], 0.15);
  ASSERT_EQ(j["fuse_runs"].size(), 1U);
  EXPECT_EQ(j["fuse_runs"][0]["fusion"], "max");
  EXPECT_EQ(j["ground_truth"]["classes"], nlohmann::json({"chair"}));
  EXPECT_EQ(j["ground_truth"]["objects"][0]["name"], "chair_1");
  EXPECT_TRUE(j["ground_truth"]["in_bounds"].get<bool>());
  const std::vector<Step> expected = ExpectedA();
  ASSERT_EQ(j["observations"].size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) {
    const nlohmann::json& o = j["observations"][i];
    const Step& e = expected[i];
    EXPECT_EQ(o["frame"], io::FormatTimestamp(0.2 * static_cast<double>(i)));
    EXPECT_EQ(o["iteration"], static_cast<int>(i / 2));
    EXPECT_NEAR(o["camera"][0].get<double>(), Camera(static_cast<int>(i)).x(), 1e-4);
    EXPECT_DOUBLE_EQ(o["distance"].get<double>(), 2.0);
    EXPECT_EQ(o["observed_class"], e.observed);
    EXPECT_EQ(static_cast<float>(o["observed_confidence"].get<double>()), e.observed_confidence);
    EXPECT_EQ(o["fused_class"], e.fused);
    EXPECT_EQ(static_cast<float>(o["fused_confidence"].get<double>()), e.fused_confidence);
    EXPECT_EQ(o["visits"], static_cast<int>(i + 1));
    EXPECT_EQ(o["flip"], e.flip);
  }
  // The CSV names the ground-truth class in every row; a voxel on no surface says none.
  Rows rows = Csv(Audit("voxel --at 1,0.5,1 --format csv --world " + World()).out);
  EXPECT_EQ(rows.at(1).at(Column(rows, "ground_truth")), "chair");
  rows = Csv(Audit("voxel --at 0.975,0.525,0.375 --format csv --world " + World()).out);
  ASSERT_EQ(rows.size(), 2U);
  EXPECT_EQ(rows[1][Column(rows, "ground_truth")], "none");
  EXPECT_EQ(rows[1][Column(rows, "observed_class")], "wall");
}

TEST_F(AuditStage, VoxelTableIsAligned) {
  const CommandResult r = Audit(std::string("voxel --key ") + kKeyA + " --world " + World());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<std::string> lines;
  std::istringstream in(r.out);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 2U + 1U + 7U) << r.out;
  EXPECT_NE(lines[0].find("voxel " + std::string(kKeyA) + " at (0.975, 0.525, 0.975)"),
            std::string::npos);
  EXPECT_NE(lines[0].find("7 updates"), std::string::npos);
  EXPECT_NE(lines[0].find("max fusion"), std::string::npos);
  EXPECT_EQ(lines[1], "ground truth: surface of chair_1 (chair)");
  // Cells hold no blanks: a column's cells start (text) or end (numbers) where its header does.
  auto cells = [](const std::string& line) {
    std::vector<std::pair<size_t, size_t>> spans;  // [begin, end)
    for (size_t i = 0; i < line.size();) {
      if (line[i] == ' ') {
        ++i;
        continue;
      }
      const size_t end = std::min(line.find(' ', i), line.size());
      spans.emplace_back(i, end);
      i = end;
    }
    return spans;
  };
  const auto header = cells(lines[2]);
  ASSERT_EQ(header.size(), 13U);
  const std::set<size_t> text_columns = {0, 6, 8, 12};
  const std::vector<Step> expected = ExpectedA();
  for (size_t l = 3; l < lines.size(); ++l) {
    const auto row = cells(lines[l]);
    const Step& e = expected[l - 3];
    ASSERT_EQ(row.size(), e.flip ? 13U : 12U) << lines[l];
    for (size_t c = 0; c < row.size(); ++c) {
      if (text_columns.count(c) != 0) {
        EXPECT_EQ(row[c].first, header[c].first) << "line " << l << " column " << c;
      } else {
        EXPECT_EQ(row[c].second, header[c].second) << "line " << l << " column " << c;
      }
    }
    EXPECT_EQ(lines[l].substr(row[6].first, row[6].second - row[6].first), e.observed);
    EXPECT_EQ(lines[l].substr(row[8].first, row[8].second - row[8].first), e.fused);
  }
}

TEST_F(AuditStage, FlipsRankVoxelsAndSummarise) {
  CommandResult r = Audit("flips --format csv");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  Rows rows = Csv(r.out);
  ASSERT_EQ(rows[0],
            (std::vector<std::string>{"rank", "key_x", "key_y", "key_z", "x", "y", "z", "updates",
                                      "flips", "first_class", "last_class", "fusion"}));
  ASSERT_EQ(rows.size(), 3U);  // A (2 flips) and B (1); C never flipped
  EXPECT_EQ(rows[1], (std::vector<std::string>{"1", "32774", "32771", "32774", "0.9750", "0.5250",
                                               "0.9750", "7", "2", "chair", "chair", "max"}));
  EXPECT_EQ(rows[2], (std::vector<std::string>{"2", "32774", "32771", "32778", "0.9750", "0.5250",
                                               "1.5750", "3", "1", "table", "bed", "max"}));
  rows = Csv(Audit("flips --format csv --top 1").out);
  ASSERT_EQ(rows.size(), 2U);
  EXPECT_EQ(rows[1][8], "2");
  rows = Csv(Audit("flips --format csv --class bed").out);
  ASSERT_EQ(rows.size(), 2U);
  EXPECT_EQ(rows[1][3], "32778");

  r = Audit("flips --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["totals"],
            nlohmann::json({{"voxels", 3}, {"updates", 11}, {"flipped_voxels", 2}, {"flips", 3}}));
  ASSERT_EQ(j["modes"].size(), 1U);
  EXPECT_EQ(j["modes"][0]["fusion"], "max");
  EXPECT_EQ(j["modes"][0]["flips"], 3);
  std::map<std::string, std::pair<int, int>> classes;
  for (const auto& c : j["classes"]) classes[c["class"]] = {c["from"], c["to"]};
  EXPECT_EQ(classes, (std::map<std::string, std::pair<int, int>>{
                         {"chair", {1, 1}}, {"sofa", {1, 1}}, {"table", {1, 0}}, {"bed", {0, 1}}}));
  EXPECT_EQ(j["pairs"].size(), 3U);
  EXPECT_EQ(j["voxels"][0]["key"], nlohmann::json({32774, 32771, 32774}));

  r = Audit("flips");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("3 voxels, 11 updates; 2 voxels flipped (66.7 %), 3 flips in all"),
            std::string::npos)
      << r.out;
  for (const char* section :
       {"voxels by flips (top 2)", "flips per class", "most frequent flips", "per fusion mode"}) {
    EXPECT_NE(r.out.find(section), std::string::npos) << section << "\n" << r.out;
  }
  // A class no voxel flipped to or from still restricts: C (wall) never flipped.
  r = Audit("flips --class wall");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("1 voxels ever fused to wall, 1 updates"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("no voxel's fused class ever changed"), std::string::npos) << r.out;
}

TEST_F(AuditStage, ObjectReportsFinalStatesFramesAndConfusions) {
  CommandResult r = Audit("object chair_1 --format json --world " + World());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  // A box of one voxel with faces on voxel boundaries: that voxel and its 26 neighbours.
  EXPECT_EQ(j["surface_voxels"], 27);
  EXPECT_EQ(j["observed"], 1);
  EXPECT_EQ(j["never_observed"], 26);
  EXPECT_EQ(j["observations"], 7);
  EXPECT_EQ(j["own_class"], 1);
  EXPECT_EQ(j["sufficiently_labelled"], 1);  // confidence 0.565, but 7 visits
  EXPECT_EQ(j["final_classes"],
            nlohmann::json::parse(R"([{"class": "chair", "voxels": 1, "verdict": "own"}])"));
  EXPECT_EQ(j["confused_with"], nlohmann::json::parse(R"([{"class": "sofa", "final_voxels": 0,
      "ever_voxels": 1, "updates": 3}])"));
  ASSERT_EQ(j["frames"].size(), 7U);
  for (size_t i = 0; i < 7; ++i) {  // one observation each: frame order
    EXPECT_EQ(j["frames"][i]["frame"], io::FormatTimestamp(0.2 * static_cast<double>(i)));
    EXPECT_EQ(j["frames"][i]["observations"], 1);
    EXPECT_EQ(j["frames"][i]["as_own_class"], i == 2 || i == 3 ? 0 : 1);
  }
  // The thresholds are options.
  j = nlohmann::json::parse(
      Audit("object chair_1 --format json --visits-threshold 8 --world " + World()).out);
  EXPECT_EQ(j["sufficiently_labelled"], 0);
  j = nlohmann::json::parse(Audit("object chair_1 --format json --visits-threshold 8 "
                                  "--confidence-threshold 0.5 --top-frames 2 --world " +
                                  World())
                                .out);
  EXPECT_EQ(j["sufficiently_labelled"], 1);
  EXPECT_EQ(j["frames"].size(), 2U);
  // By class: the same voxels here.
  j = nlohmann::json::parse(Audit("object --class bed --format json --world " + World()).out);
  EXPECT_EQ(j["object"], nullptr);
  EXPECT_EQ(j["objects"], nlohmann::json({"bed_1"}));
  EXPECT_EQ(j["observed"], 1);
  EXPECT_EQ(j["own_class"], 1);
  EXPECT_EQ(j["confused_with"][0]["class"], "table");
  // The table names the same facts.
  r = Audit("object chair_1 --world " + World());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("object chair_1 (class chair): 27 surface voxels at 0.15 m; 1 observed "
                       "(7 updates), 26 never observed"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("fused to chair: 1 voxels, 1 of them sufficiently labelled"),
            std::string::npos)
      << r.out;
}

TEST_F(AuditStage, PlotWritesFiveFilesBesideTheGivenName) {
  const fs::path out = *dir_ / "plots";
  const CommandResult r =
      Audit(std::string("voxel --key ") + kKeyA + " --plot " + (out / "history.svg").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* ext : {".png", ".svg", ".pdf", ".dat", ".gp"}) {
    EXPECT_TRUE(fs::is_regular_file(out / (std::string("history") + ext))) << ext;
  }
  const std::string dat = ReadText(out / "history.dat");
  EXPECT_NE(dat.find("# series: fused confidence"), std::string::npos);
  EXPECT_NE(dat.find("# series: fused class change"), std::string::npos);
  EXPECT_NE(r.out.find("voxel " + std::string(kKeyA)), std::string::npos);  // the table too
}

TEST_F(AuditStage, BadUsageIsOneLineAndExitTwo) {
  ExpectFailure(Audit("voxel --at 1,2"), 2, {"--at", "X,Y,Z", "'1,2'"});
  ExpectFailure(Audit("voxel --at a,b,c"), 2, {"--at"});
  ExpectFailure(Audit("voxel --key 1,2,70000"), 2, {"--key", "0..65535"});
  ExpectFailure(Audit("voxel --key 1.5,2,3"), 2, {"--key"});
  ExpectFailure(Audit("voxel"), 2, {"exactly one of --at and --key"});
  ExpectFailure(Audit(std::string("voxel --at 1,1,1 --key ") + kKeyA), 2, {"exactly one"});
  ExpectFailure(Audit("voxel --at 1,1,1 --format xml"), 2, {"--format"});
  ExpectFailure(Audit("voxel --at 1,1,1 --plot out.jpg"), 2, {"--plot", "FILE.png"});
  ExpectFailure(Audit("voxel --at 1,1,1 --plot 'my plot.png'"), 2, {"--plot"});
  ExpectFailure(Audit(""), 2, {"usage"});
  ExpectFailure(Audit("flips --top 0"), 2, {"--top"});
  ExpectFailure(Audit("flips --class chiar"), 2,
                {"--class", "unknown class 'chiar'", "closest: chair"});
  ExpectFailure(Audit("object chiar_1 --world " + World()), 2,
                {"no object 'chiar_1'", "closest: chair_1, bed_1"});
  ExpectFailure(Audit("object --class sofa --world " + World()), 2,
                {"--class", "no object of class 'sofa'"});
  ExpectFailure(Audit("object --class nope --world " + World()), 2, {"unknown class 'nope'"});
  ExpectFailure(Audit("object chair_1 --class chair --world " + World()), 2, {"exactly one"});
  ExpectFailure(Audit("object chair_1 --format csv"), 2, {"table or json"});
  ExpectFailure(RunStage("semexp-audit", "--run " + (*dir_ / "nowhere").string() + " flips"), 2,
                {"run.db not found"});
  EXPECT_FALSE(fs::exists(*dir_ / "nowhere"));  // and nothing was created
}

TEST_F(AuditStage, MissingDataIsOneLineAndExitOne) {
  // A free voxel between A and C: inside the recorded box, no update; the nearest is named.
  ExpectFailure(Audit("voxel --at 0.975,0.525,0.675"), 1,
                {"run.db", "no recorded update of voxel 32774,32771,32772",
                 "nearest voxel with updates: --key 32774,32771,32770"});
  ExpectFailure(
      Audit("voxel --at 50,50,50"), 1,
      {"outside the map's bounds", "nearest voxel with updates: --key " + std::string(kKeyB)});
  ExpectFailure(Audit("voxel --at 1e6,0,0"), 1, {"outside the map's extent"});
  ExpectFailure(Audit("flips --class person"), 1, {"no voxel was ever fused to class 'person'"});
  ExpectFailure(Audit("object chair_1"), 1, {"world.json", "give --world"});
  ExpectFailure(Audit("object chair_1 --world " + (*dir_ / "none.json").string()), 1,
                {"none.json"});
}

TEST_F(AuditStage, RunsWithoutHistoryNameWhatToRun) {
  // Not fused: a run.db, a flight and clouds.
  const fs::path unfused = *dir_ / "unfused";
  fs::create_directories(unfused);
  fs::copy(Run() / "flight", unfused / "flight", fs::copy_options::recursive);
  { db::Database::Open(unfused / "run.db"); }
  ExpectFailure(RunStage("semexp-audit", "--run " + unfused.string() + " flips"), 1,
                {"voxel_updates",
                 "never fused (run semexp-segment, semexp-annotate, then "
                 "semexp-fuse first)"});
  fs::copy(Run() / "clouds", unfused / "clouds", fs::copy_options::recursive);
  ExpectFailure(RunStage("semexp-audit", "--run " + unfused.string() + " flips"), 1,
                {"never fused (run semexp-fuse first)"});
  // Fused with --history false.
  ASSERT_EQ(RunStage("semexp-fuse", "--quiet --history false --run " + unfused.string()).exit_code,
            0);
  ExpectFailure(RunStage("semexp-audit", "--run " + unfused.string() + " voxel --at 1,0.5,1"), 1,
                {"--history false", "rerun semexp-fuse --history true"});
  // Fused clouds without labels: no semantic update at all.
  const fs::path unlabelled = *dir_ / "unlabelled";
  WriteHandMadeRun(unlabelled, false);
  ASSERT_EQ(RunStage("semexp-fuse", "--quiet --run " + unlabelled.string()).exit_code, 0);
  ExpectFailure(RunStage("semexp-audit", "--run " + unlabelled.string() + " flips"), 1,
                {"voxel_updates: empty", "recorded no labelled voxel"});
}

// A small explored run through the offline chain: the synthetic segmentation confuses classes,
// so some voxel flips, and its history shows the change.
TEST(Audit, SmallExploredRun) {
  TempDir dir;
  const fs::path run = dir / "run";
  ASSERT_EQ(RunStage("semexp-explore", "--quiet --world " + std::string(SEMEXP_SOURCE_DIR) +
                                           "/data/worlds/simple_room.json --iterations 6 "
                                           "--width 160 --height 120 --run " +
                                           run.string())
                .exit_code,
            0);
  const std::string quiet = "--quiet --run " + run.string();
  for (const char* stage : {"semexp-segment", "semexp-annotate", "semexp-fuse"}) {
    const CommandResult r = RunStage(stage, quiet);
    ASSERT_EQ(r.exit_code, 0) << stage << ": " << r.err;
  }
  CommandResult r = RunStage("semexp-audit", quiet + " flips --format csv --top 5");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Rows flips = Csv(r.out);
  ASSERT_GE(flips.size(), 2U) << r.out;
  const std::vector<std::string>& top = flips[1];
  const int top_flips = std::stoi(top[8]);
  EXPECT_GE(top_flips, 1);

  r = RunStage("semexp-audit",
               quiet + " voxel --format csv --key " + top[1] + "," + top[2] + "," + top[3]);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Rows history = Csv(r.out);
  ASSERT_EQ(static_cast<int>(history.size()) - 1, std::stoi(top[7])) << r.out;
  std::set<std::string> fused;
  int marked = 0;
  for (size_t i = 1; i < history.size(); ++i) {
    fused.insert(history[i][Column(history, "fused_class")]);
    marked += history[i][Column(history, "flip")] == "1" ? 1 : 0;
    EXPECT_NE(history[i][Column(history, "camera_x")], "");      // the frames table's pose
    EXPECT_NE(history[i][Column(history, "ground_truth")], "");  // RUN/world.json
    if (i > 1) {  // every update is a frame that observed the voxel
      EXPECT_GT(std::stoi(history[i][Column(history, "visits")]),
                std::stoi(history[i - 1][Column(history, "visits")]));
    }
  }
  EXPECT_GE(fused.size(), 2U);
  EXPECT_EQ(marked, top_flips);
  EXPECT_EQ(history.back()[Column(history, "fused_class")], top[10]);

  r = RunStage("semexp-audit", quiet + " object --class wall --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["surface_voxels"].get<int>(), 0);
  EXPECT_GT(j["observed"].get<int>(), 0);
  EXPECT_GT(j["own_class"].get<int>(), 0);
}

}  // namespace
}  // namespace semexp
