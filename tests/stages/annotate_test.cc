// semexp-annotate end to end: a simulated flight plus segmentation files written here (from the
// ground-truth labels) → RUN/clouds, checked point by point, in run.db, and on bad input.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "pipeline/cloud/cloud.h"
#include "pipeline/io/pcd.h"
#include "pipeline/core/fs.h"
#include "pipeline/db/database.h"
#include "pipeline/io/flight.h"
#include "pipeline/io/image_io.h"
#include "pipeline/io/segmentation_io.h"
#include "tests/support/run_command.h"

namespace semexp {

using namespace semexp::io;  // the file formats under test
namespace {

using cloud::AnnotatedCloud;
using io::CloudPath;
using io::ReadCloud;
using testing::CommandResult;
using testing::CountLines;
using testing::ReadText;
using testing::RunStage;
using testing::TempDir;
using testing::WriteText;

// A 6 × 6 m room with a box; walls at 3 m from the centre lie beyond the flight's 2.5 m range.
const char* kWorld = R"({
  "format": "semexp-world/1", "name": "box_room", "label_set": "ade20k150",
  "bounds": {"min": [-3, -3, 0], "max": [3, 3, 2.5]},
  "start": {"position": [0, 0, 1]},
  "objects": [
    {"name": "walls", "class": "wall", "parts": [
      {"shape": "box", "size": [0.1, 6, 2.5], "position": [3, 0, 1.25], "color": [200, 200, 190]},
      {"shape": "box", "size": [0.1, 6, 2.5], "position": [-3, 0, 1.25], "color": [200, 200, 190]},
      {"shape": "box", "size": [6, 0.1, 2.5], "position": [0, 3, 1.25], "color": [190, 200, 200]},
      {"shape": "box", "size": [6, 0.1, 2.5], "position": [0, -3, 1.25], "color": [190, 200, 200]}]},
    {"name": "floor", "class": "floor", "parts": [
      {"shape": "box", "size": [6, 6, 0.1], "position": [0, 0, -0.05], "color": [120, 90, 60]}]},
    {"name": "box", "class": "chair", "parts": [
      {"shape": "box", "size": [0.6, 0.6, 0.8], "position": [1.5, 0.2, 0.4], "color": [150, 40, 40]}]}
  ]
})";

// Looking along +x, then along +y from 0.5 m to the left.
const char* kTrajectory =
    "0.000000 0 0 1 -0.5 0.5 -0.5 0.5\n"
    "0.200000 0 0.5 1 -0.7071067811865476 0 0 0.7071067811865476\n";

constexpr float kConfidence = 0.9F;

// A run directory with a flight and segmentation files, built once and copied per test.
class Annotate : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    base_ = new TempDir();
    WriteText(*base_ / "world.json", kWorld);
    WriteText(*base_ / "traj.txt", kTrajectory);
    const CommandResult r =
        RunStage("semexp-simulate", "--world " + (*base_ / "world.json").string() +
                                        " --trajectory " + (*base_ / "traj.txt").string() +
                                        " --run " + (*base_ / "run").string() +
                                        " --width 64 --height 48 --max-range 2.5 --quiet");
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() {
    delete base_;
    base_ = nullptr;
  }

  void SetUp() override {
    ASSERT_NE(base_, nullptr);
    fs::copy(*base_ / "run", run(), fs::copy_options::recursive);
    flight_ = io::ReadFlight(run() / "flight");
  }

  fs::path run() const { return dir_ / "run"; }
  fs::path seg_dir() const { return run() / "segmentation"; }

  // Segmentation from the ground truth: the true class with kConfidence, and with top-k the next
  // two classes (by id) sharing the rest.
  void WriteSegmentation(bool topk, const std::string& backend = "precomputed") const {
    fs::create_directories(seg_dir());
    io::SegmentationInfo info;
    info.backend = backend;
    info.has_images = backend != "none";
    info.has_topk = topk;
    info.frames = flight_.frames.size();
    io::WriteInfo(seg_dir(), info);
    if (!info.has_images) return;
    for (size_t i = 0; i < flight_.frames.size(); ++i) {
      segmentation::FrameSegmentation f;
      f.labels = io::LoadLabels(flight_, i);
      f.confidence = ImageU16(f.labels.width, f.labels.height);
      if (topk) {
        f.topk_class = ImageU8(f.labels.width, f.labels.height, 3);
        f.topk_prob = ImageU16(f.labels.width, f.labels.height, 3);
      }
      for (int v = 0; v < f.labels.height; ++v) {
        for (int u = 0; u < f.labels.width; ++u) {
          const uint8_t label = f.labels.at(u, v);
          if (label == 0) continue;
          f.confidence.at(u, v) = segmentation::EncodeUnit(kConfidence);
          if (!topk) continue;
          const uint8_t others[3] = {label, static_cast<uint8_t>(label % 150 + 1),
                                     static_cast<uint8_t>((label + 1) % 150 + 1)};
          const float probs[3] = {kConfidence, 0.07F, 0.03F};
          for (int k = 0; k < 3; ++k) {
            f.topk_class.at(u, v, k) = others[k];
            f.topk_prob.at(u, v, k) = segmentation::EncodeUnit(probs[k]);
          }
        }
      }
      io::WriteFrame(seg_dir(), flight_.frames[i].timestamp, f);
    }
  }

  CommandResult Run(const std::string& extra = "") const {
    return RunStage("semexp-annotate", "--run " + run().string() + " --quiet " + extra);
  }

  std::map<std::string, std::string> CloudHashes() const {
    std::map<std::string, std::string> hashes;
    for (const auto& e : fs::directory_iterator(run() / "clouds")) {
      hashes[e.path().filename().string()] = Sha256File(e.path());
    }
    return hashes;
  }

  // The (stage, status, error) of the last stage run.
  std::vector<std::string> LastStageRun() const {
    db::Database database = db::Database::Open(run() / "run.db");
    auto q = database.Prepare(
        "SELECT stage, status, coalesce(error, '') FROM stage_runs ORDER BY id DESC LIMIT 1");
    if (!q.Step()) return {};
    return {q.Text(0), q.Text(1), q.Text(2)};
  }

  TempDir dir_;
  io::Flight flight_;
  static TempDir* base_;
};

TempDir* Annotate::base_ = nullptr;

TEST_F(Annotate, HelpListsEveryOptionWithItsDefault) {
  const CommandResult r = RunStage("semexp-annotate", "--help");
  ASSERT_EQ(r.exit_code, 0);
  for (const char* expected : {"--far TEXT:{carve,drop}=carve", "--downsample FLOAT=0",
                               "--pcd-data TEXT:{binary_compressed,binary}=binary_compressed",
                               "--run TEXT REQUIRED", "--config", "--quiet", "--progress"}) {
    EXPECT_NE(r.out.find(expected), std::string::npos) << expected << "\n" << r.out;
  }
}

// Every valid depth pixel, in row-major order, at T_W_C · Backproject(u, v, z), with the
// segmentation's label inside the range and label 0 beyond it.
TEST_F(Annotate, EachCloudHoldsEveryValidPixelAtItsWorldPoint) {
  WriteSegmentation(false);
  const CommandResult r = Run();
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const PinholeCamera& camera = flight_.camera;
  const float conf = segmentation::DecodeUnit(segmentation::EncodeUnit(kConfidence));
  size_t far_points = 0;
  std::set<uint32_t> labels_seen;
  for (size_t i = 0; i < flight_.frames.size(); ++i) {
    SCOPED_TRACE(flight_.frames[i].timestamp);
    const fs::path pcd = CloudPath(run(), flight_.frames[i].timestamp);
    const AnnotatedCloud cloud = ReadCloud(pcd);
    EXPECT_NE(ReadText(pcd).find("\nDATA binary_compressed\n"), std::string::npos);  // default
    const Transform& T_W_C = flight_.frames[i].T_W_C;
    EXPECT_EQ(cloud.T_W_C.translation(), T_W_C.translation());  // the viewpoint, exactly
    EXPECT_TRUE(cloud.T_W_C.linear().isApprox(T_W_C.linear(), 1e-12));
    EXPECT_FALSE(cloud.has_topk);
    const ImageU16 depth = io::LoadDepth(flight_, i);
    const ImageU8 truth = io::LoadLabels(flight_, i);
    size_t n = 0;
    for (int v = 0; v < camera.height; ++v) {
      for (int u = 0; u < camera.width; ++u) {
        const double z = depth.at(u, v) / camera.depth_scale;
        if (depth.at(u, v) == 0 || z < camera.min_range) continue;
        ASSERT_LT(n, cloud.points.size());
        const cloud::AnnotatedPoint& p = cloud.points[n++];
        const Eigen::Vector3d expected = T_W_C * camera.Backproject(u, v, z);
        ASSERT_LT((p.p_W.cast<double>() - expected).norm(), 1e-5) << u << "," << v;
        if (z > camera.max_range) {
          ++far_points;
          EXPECT_EQ(p.label, 0U);
          EXPECT_EQ(p.confidence, 0.0F);
        } else {
          EXPECT_EQ(p.label, truth.at(u, v));
          EXPECT_EQ(p.confidence, conf);
          labels_seen.insert(p.label);
        }
      }
    }
    EXPECT_EQ(n, cloud.points.size());
  }
  EXPECT_GT(far_points, 0U);           // the walls straight ahead are beyond 2.5 m
  EXPECT_TRUE(labels_seen.count(20));  // chair (ADE20K id 19)
  EXPECT_TRUE(labels_seen.count(4));   // floor (id 3)
}

TEST_F(Annotate, RecordsInputsAndOutputsWithTheirHashes) {
  WriteSegmentation(false);
  ASSERT_EQ(Run("--far drop").exit_code, 0);
  EXPECT_EQ(LastStageRun(), (std::vector<std::string>{"annotate", "ok", ""}));
  db::Database database = db::Database::Open(run() / "run.db");
  auto options = database.Prepare("SELECT options_json FROM stage_runs WHERE stage = 'annotate'");
  ASSERT_TRUE(options.Step());
  EXPECT_NE(options.Text(0).find("\"far\":\"drop\""), std::string::npos) << options.Text(0);
  auto artifacts = database.Prepare(
      "SELECT a.role, a.path, a.sha256, a.bytes FROM artifacts a JOIN stage_runs s"
      " ON a.stage_run_id = s.id WHERE s.stage = 'annotate' ORDER BY a.id");
  std::set<std::string> inputs;
  std::set<std::string> outputs;
  while (artifacts.Step()) {
    const fs::path path = run() / artifacts.Text(1);
    EXPECT_EQ(artifacts.Text(2), Sha256File(path)) << path;
    EXPECT_EQ(artifacts.Int64(3), static_cast<int64_t>(fs::file_size(path))) << path;
    (artifacts.Text(0) == "in" ? inputs : outputs).insert(artifacts.Text(1));
  }
  const std::string ts = flight_.frames[1].timestamp;
  for (const std::string& name : std::vector<std::string>{
           "flight/flight.yaml", "flight/groundtruth.txt", "flight/depth/" + ts + ".png",
           "segmentation/segmentation.yaml", "segmentation/" + ts + ".label.png",
           "segmentation/" + ts + ".conf.png"}) {
    EXPECT_TRUE(inputs.count(name)) << name;
  }
  std::set<std::string> clouds;
  for (const auto& f : flight_.frames) clouds.insert("clouds/" + f.timestamp + ".pcd");
  EXPECT_EQ(outputs, clouds);
}

TEST_F(Annotate, AnnotatingTwiceGivesByteIdenticalClouds) {
  WriteSegmentation(true);
  ASSERT_EQ(Run().exit_code, 0);
  const auto first = CloudHashes();
  ASSERT_EQ(first.size(), flight_.frames.size());
  ASSERT_EQ(Run().exit_code, 0);
  EXPECT_EQ(CloudHashes(), first);
}

TEST_F(Annotate, EveryCloudOpensWithPclTools) {
  const fs::path pcd2ply = "/usr/bin/pcl_pcd2ply";
  if (!fs::exists(pcd2ply)) GTEST_SKIP() << "pcl-tools not installed";
  WriteSegmentation(true);
  ASSERT_EQ(Run().exit_code, 0);
  for (const auto& f : flight_.frames) {
    const fs::path pcd = CloudPath(run(), f.timestamp);
    const fs::path ply = dir_ / (f.timestamp + ".ply");
    const std::string cmd =
        pcd2ply.string() + " " + pcd.string() + " " + ply.string() + " >/dev/null 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    const std::string vertices =
        "element vertex " + std::to_string(ReadCloud(pcd).points.size()) + "\n";
    EXPECT_NE(ReadText(ply).find(vertices), std::string::npos) << vertices;
  }
}

TEST_F(Annotate, TopKSegmentationGivesRanksTwoAndThree) {
  WriteSegmentation(true);
  ASSERT_EQ(Run().exit_code, 0);
  const AnnotatedCloud cloud = ReadCloud(CloudPath(run(), flight_.frames[0].timestamp));
  ASSERT_TRUE(cloud.has_topk);
  size_t labelled = 0;
  for (const auto& p : cloud.points) {
    if (p.label == 0) continue;
    ++labelled;
    EXPECT_EQ(p.label_alt[0], p.label % 150 + 1);
    EXPECT_EQ(p.label_alt[1], (p.label + 1) % 150 + 1);
    EXPECT_NEAR(p.confidence_alt[0], 0.07F, 1e-4);
  }
  EXPECT_GT(labelled, 0U);
}

TEST_F(Annotate, FarDropKeepsOnlyDepthWithinRange) {
  WriteSegmentation(false);
  ASSERT_EQ(Run("--far drop").exit_code, 0);
  const AnnotatedCloud cloud = ReadCloud(CloudPath(run(), flight_.frames[0].timestamp));
  const ImageU16 depth = io::LoadDepth(flight_, 0);
  size_t in_range = 0;
  for (uint16_t d : depth.data) {
    const double z = d / flight_.camera.depth_scale;
    in_range += d != 0 && z >= flight_.camera.min_range && z <= flight_.camera.max_range;
  }
  EXPECT_EQ(cloud.points.size(), in_range);
  for (const auto& p : cloud.points) EXPECT_NE(p.label, 0U);  // every in-range pixel is labelled
}

TEST_F(Annotate, DownsamplingChoosesLabelsAndNeverInventsThem) {
  WriteSegmentation(false);
  ASSERT_EQ(Run().exit_code, 0);
  const AnnotatedCloud full = ReadCloud(CloudPath(run(), flight_.frames[0].timestamp));
  ASSERT_EQ(Run("--downsample 0.3").exit_code, 0);
  const AnnotatedCloud coarse = ReadCloud(CloudPath(run(), flight_.frames[0].timestamp));
  EXPECT_LT(coarse.points.size(), full.points.size() / 2);
  EXPECT_GT(coarse.points.size(), 0U);
  std::set<uint32_t> full_labels;
  for (const auto& p : full.points) full_labels.insert(p.label);
  const float conf = segmentation::DecodeUnit(segmentation::EncodeUnit(kConfidence));
  for (const auto& p : coarse.points) {
    EXPECT_TRUE(full_labels.count(p.label)) << p.label;
    if (p.label != 0) {
      EXPECT_FLOAT_EQ(p.confidence, conf);
    }
  }
}

TEST_F(Annotate, BackendNoneGivesUnlabelledClouds) {
  WriteSegmentation(false, "none");
  ASSERT_EQ(Run().exit_code, 0);
  const AnnotatedCloud cloud = ReadCloud(CloudPath(run(), flight_.frames[1].timestamp));
  EXPECT_GT(cloud.points.size(), 0U);
  for (const auto& p : cloud.points) EXPECT_EQ(p.label, 0U);
}

TEST_F(Annotate, BadUsageExitsWithTwo) {
  WriteSegmentation(false);
  EXPECT_EQ(Run("--far sideways").exit_code, 2);
  EXPECT_EQ(Run("--downsample -1").exit_code, 2);
  EXPECT_FALSE(fs::exists(run() / "clouds"));
}

struct BadInput {
  const char* name;
  const char* file;      // the file the error must name (relative to the run)
  const char* expected;  // in the one-line error
};
void PrintTo(const BadInput& c, std::ostream* os) { *os << c.name; }

class AnnotateBadInput : public Annotate, public ::testing::WithParamInterface<BadInput> {
 protected:
  // Breaks the run as the case says (after valid segmentation files were written).
  void Break(const std::string& name) {
    const std::string ts = flight_.frames[1].timestamp;
    const fs::path depth = run() / "flight" / "depth" / (ts + ".png");
    if (name == "truncated_depth") {
      const std::string bytes = ReadText(depth);
      WriteText(depth, bytes.substr(0, bytes.size() / 2));
    } else if (name == "depth_8bit") {
      io::WritePng(depth, ImageU8(64, 48, 1, 7));
    } else if (name == "label_wrong_size") {
      io::WritePng(io::LabelPath(seg_dir(), ts), ImageU8(32, 24, 1, 1));
    } else if (name == "label_not_in_set") {
      ImageU8 labels = io::ReadPngGray8(io::LabelPath(seg_dir(), ts));
      labels.at(5, 6) = 200;
      io::WritePng(io::LabelPath(seg_dir(), ts), labels);
    } else if (name == "nan_in_pose") {
      const fs::path gt = run() / "flight" / "groundtruth.txt";
      std::string text = ReadText(gt);
      const std::string from = ts + " 0.000000 0.500000";
      const size_t at = text.find(from);
      ASSERT_NE(at, std::string::npos) << text;
      text.replace(at, from.size(), ts + " 0.000000 nan");
      WriteText(gt, text);
    } else if (name == "no_segmentation") {
      fs::remove_all(seg_dir());
    } else if (name == "frames_mismatch") {
      std::string yaml = ReadText(seg_dir() / "segmentation.yaml");
      yaml.replace(yaml.find("frames: 2"), 9, "frames: 1");
      WriteText(seg_dir() / "segmentation.yaml", yaml);
    } else {
      FAIL() << name;
    }
  }
};

TEST_P(AnnotateBadInput, FailsWithOneLineNamingTheFileAndLeavesNoClouds) {
  const BadInput& c = GetParam();
  WriteSegmentation(false);
  Break(c.name);
  const CommandResult r = Run();
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(CountLines(r.err), 1) << r.err;
  const std::string file = (run() / c.file).string();
  EXPECT_NE(r.err.find(file), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(c.expected), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(run() / "clouds"));
  for (const auto& e : fs::directory_iterator(run())) {
    EXPECT_EQ(e.path().filename().string().find(".clouds.tmp"), std::string::npos) << e.path();
  }
  const auto stage_run = LastStageRun();
  ASSERT_EQ(stage_run.size(), 3U);
  EXPECT_EQ(stage_run[0], "annotate");
  EXPECT_EQ(stage_run[1], "failed");
  EXPECT_NE(stage_run[2].find(c.expected), std::string::npos) << stage_run[2];
}

INSTANTIATE_TEST_SUITE_P(
    Inputs, AnnotateBadInput,
    ::testing::Values(
        BadInput{"truncated_depth", "flight/depth/0.200000.png", "not a readable PNG"},
        BadInput{"depth_8bit", "flight/depth/0.200000.png",
                 "bit depth: expected a 16-bit PNG, got 8-bit"},
        BadInput{"label_wrong_size", "segmentation/0.200000.label.png",
                 "size: expected 64x48 (the flight's camera), got 32x24"},
        BadInput{"label_not_in_set", "segmentation/0.200000.label.png",
                 "pixel (5, 6): class id + 1 = 200 is not in label set 'ade20k150'"},
        BadInput{"nan_in_pose", "flight/groundtruth.txt", "expected a finite number"},
        BadInput{"no_segmentation", "segmentation", "not found (run semexp-segment first)"},
        BadInput{"frames_mismatch", "segmentation/segmentation.yaml",
                 "frames: segmented 1 frames, the flight has 2"}),
    [](const ::testing::TestParamInfo<BadInput>& p) { return std::string(p.param.name); });

TEST_F(Annotate, FailedRerunKeepsThePreviousClouds) {
  WriteSegmentation(false);
  ASSERT_EQ(Run().exit_code, 0);
  const auto before = CloudHashes();
  io::WritePng(run() / "flight" / "depth" / (flight_.frames[1].timestamp + ".png"),
               ImageU8(64, 48));
  EXPECT_EQ(Run().exit_code, 1);
  EXPECT_EQ(CloudHashes(), before);
}

}  // namespace
}  // namespace semexp
