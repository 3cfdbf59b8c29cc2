// semexp-import end to end: TUM and 3DMatch folders written here → RUN/flight, checked by hand;
// the offline chain on the imported flights; bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "pipeline/core/fs.h"
#include "pipeline/io/flight.h"
#include "pipeline/io/image_io.h"
#include "pipeline/io/trajectory.h"
#include "tests/support/run_command.h"

namespace semexp {
namespace {

using testing::CommandResult;
using testing::CountLines;
using testing::ReadText;
using testing::RunStage;
using testing::TempDir;
using testing::WriteText;

constexpr int kW = 40;
constexpr int kH = 30;

ImageU8 Rgb(int seed) {
  ImageU8 img(kW, kH, 3);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      for (int c = 0; c < 3; ++c) img.at(x, y, c) = static_cast<uint8_t>(x * 5 + y * 3 + c + seed);
    }
  }
  return img;
}

// A flat wall `metres` ahead.
ImageU16 Depth(double metres, double scale) {
  return ImageU16(kW, kH, 1, static_cast<uint16_t>(std::lround(metres * scale)));
}

// rgb at 1.0 … 1.5 s; depth offset by −9…+18 ms (none near 1.4); ground truth at 0.9, 1.1, 1.3,
// 1.45 s, so the depth at 1.491 lies after it and that frame is dropped.
struct Tum {
  TempDir dir;
  fs::path src = dir / "tum";
  Tum() {
    fs::create_directories(src / "rgb");
    fs::create_directories(src / "depth");
    std::string rgb_txt = "# color images\n# timestamp filename\n";
    const char* rgb_stamps[] = {"1.000000", "1.100000", "1.200000",
                                "1.300000", "1.400000", "1.500000"};
    for (int i = 0; i < 6; ++i) {
      const std::string s = rgb_stamps[i];
      rgb_txt += s + " rgb/" + s + ".png\n";
      if (i == 1) {  // an 8-bit gray colour image: converted, not copied
        io::WritePng(src / "rgb" / (s + ".png"), ImageU8(kW, kH, 1, 77));
      } else {
        io::WritePng(src / "rgb" / (s + ".png"), Rgb(i));
      }
    }
    WriteText(src / "rgb.txt", rgb_txt);
    std::string depth_txt = "# depth maps\n";
    for (const char* s : {"1.012", "1.095", "1.207", "1.318", "1.491"}) {
      depth_txt += std::string(s) + " depth/" + s + ".png\n";
      io::WritePng(src / "depth" / (std::string(s) + ".png"), Depth(2.0, 5000));
    }
    WriteText(src / "depth.txt", depth_txt);
    WriteText(src / "groundtruth.txt",
              "# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n"
              "0.9 0 0 0 0 0 0 1\n"
              "1.1 0.2 0 0 0 0 0 1\n"
              "1.3 0.2 0.4 0 0 0 0.7071067811865476 0.7071067811865476\n"
              "1.45 0.2 0.4 0.3 0 0 0.7071067811865476 0.7071067811865476\n");
    WriteText(dir / "camera.yaml",
              "image_width: 40\nimage_height: 30\n"
              "camera_matrix: {rows: 3, cols: 3, data: [40, 0, 19.5, 0, 40, 14.5, 0, 0, 1]}\n"
              "distortion_coefficients: {rows: 1, cols: 5, data: [0, 0, 0, 0, 0]}\n");
  }
  std::string Args(const fs::path& run, const std::string& extra = "") const {
    return "tum " + src.string() + " --camera " + (dir / "camera.yaml").string() + " --run " +
           run.string() + " --quiet " + extra;
  }
};

// Yaw about the camera's z (the fixture's quaternions turn about z).
Transform Yaw(double yaw, const Eigen::Vector3d& t) {
  return MakeTransform(t, Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())));
}

void ExpectPose(const io::StampedPose& got, const std::string& stamp, const Transform& want) {
  EXPECT_EQ(got.timestamp, stamp);
  EXPECT_TRUE(got.T_W_C.translation().isApprox(want.translation(), 1e-6))
      << stamp << ": " << got.T_W_C.translation().transpose();
  EXPECT_TRUE(got.T_W_C.linear().isApprox(want.linear(), 1e-6)) << stamp;
}

TEST(ImportTum, AssociatesInterpolatesAndCopies) {
  Tum f;
  const fs::path run = f.dir / "run";
  const CommandResult r = RunStage("semexp-import", f.Args(run));
  ASSERT_EQ(r.exit_code, 0) << r.err;

  const auto gt = io::ReadTumTrajectory(run / "flight" / "groundtruth.txt");
  ASSERT_EQ(gt.size(), 4u);  // 1.4 has no depth; 1.5's depth (1.491) is after the ground truth
  const double pi = std::numbers::pi;
  // Poses at the depth stamps, by hand: 1.012 and 1.095 between 0.9 and 1.1 (s = 0.56, 0.975),
  // 1.207 between 1.1 and 1.3 (s = 0.535: yaw 0.535 × 90°), 1.318 between 1.3 and 1.45 (s = 0.12).
  ExpectPose(gt[0], "1.000000", Yaw(0, {0.112, 0, 0}));
  ExpectPose(gt[1], "1.100000", Yaw(0, {0.195, 0, 0}));
  ExpectPose(gt[2], "1.200000", Yaw(0.535 * pi / 2, {0.2, 0.214, 0}));
  ExpectPose(gt[3], "1.300000", Yaw(pi / 2, {0.2, 0.4, 0.036}));

  const io::Flight flight = io::ReadFlight(run / "flight");
  EXPECT_EQ(flight.camera.width, kW);
  EXPECT_EQ(flight.camera.fx, 40);
  EXPECT_EQ(flight.camera.cy, 14.5);
  EXPECT_EQ(flight.camera.depth_scale, 5000);
  // 8-bit RGB and 16-bit gray sources are the flight's bytes; the gray colour image is converted.
  EXPECT_EQ(ReadText(flight.RgbPath(0)), ReadText(f.src / "rgb" / "1.000000.png"));
  EXPECT_EQ(ReadText(flight.DepthPath(2)), ReadText(f.src / "depth" / "1.207.png"));
  const ImageU8 converted = io::LoadRgb(flight, 1);
  EXPECT_EQ(converted.channels, 3);
  EXPECT_EQ(converted.at(3, 4, 2), 77);
  EXPECT_EQ(io::LoadDepth(flight, 3).at(0, 0), 10000);
  EXPECT_NE(ReadText(run / "flight" / "depth.txt").find("1.300000 depth/1.300000.png"),
            std::string::npos);
}

TEST(ImportTum, LogsTheDroppedFrames) {
  Tum f;
  const CommandResult r = RunStage(
      "semexp-import", "tum " + f.src.string() + " --preset fr1 --run " + (f.dir / "run").string());
  // fr1 is 640×480: the 40×30 images are refused, after the association was logged.
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("dropped 1"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("expected 640×480"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(f.dir / "run" / "flight"));
}

// Frame XXXXXX of seq-NN: a wall 1.5 m ahead of a camera moved along x by 0.1 m per frame.
struct ThreeDMatch {
  TempDir dir;
  fs::path src = dir / "scene";
  ThreeDMatch() {
    WriteText(src / "camera-intrinsics.txt",
              " 4.00000000e+01\t 0.00000000e+00\t 1.95000000e+01\t\n"
              " 0.00000000e+00\t 4.00000000e+01\t 1.45000000e+01\t\n"
              " 0.00000000e+00\t 0.00000000e+00\t 1.00000000e+00\t\n");
    Add("seq-02", 1, 0.5);
    Add("seq-01", 2, 0.2);
    Add("seq-01", 0, 0.0);
  }
  void Add(const std::string& seq, int frame, double x) const {
    char stem[32];
    std::snprintf(stem, sizeof stem, "frame-%06d", frame);
    const fs::path base = src / seq / stem;
    fs::create_directories(base.parent_path());
    io::WritePng(base.string() + ".color.png", Rgb(frame));
    io::WritePng(base.string() + ".depth.png", Depth(1.5, 1000));
    std::ostringstream pose;
    pose << "1 0 0 " << x << "\n0 1 0 0\n0 0 1 0\n0 0 0 1\n";
    WriteText(base.string() + ".pose.txt", pose.str());
  }
};

TEST(ImportThreeDMatch, SequencesThenFramesWithSyntheticStamps) {
  ThreeDMatch f;
  const fs::path run = f.dir / "run";
  const CommandResult r =
      RunStage("semexp-import", "3dmatch " + f.src.string() + " --run " + run.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const io::Flight flight = io::ReadFlight(run / "flight");
  ASSERT_EQ(flight.frames.size(), 3u);
  EXPECT_EQ(flight.frames[0].timestamp, "1000.000000");
  EXPECT_EQ(flight.frames[1].timestamp, "1000.066667");  // frame 2 at 30 Hz
  EXPECT_EQ(flight.frames[2].timestamp, "2000.033333");
  EXPECT_NEAR(flight.frames[1].T_W_C.translation().x(), 0.2, 1e-9);
  EXPECT_NEAR(flight.frames[2].T_W_C.translation().x(), 0.5, 1e-9);
  EXPECT_EQ(flight.camera.width, kW);
  EXPECT_EQ(flight.camera.fx, 40);
  EXPECT_EQ(flight.camera.depth_scale, 1000);
  EXPECT_EQ(ReadText(flight.DepthPath(1)), ReadText(f.src / "seq-01" / "frame-000002.depth.png"));
}

void ExpectChainRuns(const fs::path& run) {
  const std::pair<const char*, const char*> stages[] = {
      {"semexp-segment", " --backend none"}, {"semexp-annotate", ""}, {"semexp-fuse", ""},
      {"semexp-metrics", ""}, {"semexp-render", " --width 320 --height 240"}};
  for (const auto& [exe, extra] : stages) {
    const CommandResult r = RunStage(exe, "--run " + run.string() + " --quiet" + extra);
    ASSERT_EQ(r.exit_code, 0) << exe << ": " << r.err;
  }
  EXPECT_TRUE(fs::exists(run / "map" / "map.ot"));
  EXPECT_GT(fs::file_size(run / "map" / "map.bt"), 0u);
  // No world: metrics of what needs no ground truth, and the map rendered with the flown path.
  EXPECT_TRUE(fs::exists(run / "metrics" / "iterations.csv"));
  EXPECT_TRUE(fs::exists(run / "figures" / "map.png"));
  EXPECT_TRUE(fs::exists(run / "figures" / "plots" / "coverage.png"));
}

TEST(ImportChain, SegmentAnnotateFuseMetricsRenderOnImportedFlights) {
  Tum tum;
  ASSERT_EQ(RunStage("semexp-import", tum.Args(tum.dir / "run")).exit_code, 0);
  ExpectChainRuns(tum.dir / "run");
  ThreeDMatch tdm;
  const fs::path run = tdm.dir / "run";
  ASSERT_EQ(
      RunStage("semexp-import", "3dmatch " + tdm.src.string() + " --quiet --run " + run.string())
          .exit_code,
      0);
  ExpectChainRuns(run);
}

// Bad input: one line on stderr naming the file, the exit code, and no RUN/flight.
void ExpectFails(const std::string& args, const fs::path& run, const std::string& names,
                 int code = 1) {
  const CommandResult r = RunStage("semexp-import", args);
  EXPECT_EQ(r.exit_code, code) << args << "\n" << r.err;
  EXPECT_EQ(CountLines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(names), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(run / "flight"));
}

TEST(ImportTum, BadInput) {
  {
    Tum f;
    WriteText(f.src / "depth.txt", "1.012 depth/1.012.png\n1.095 depth/missing.png\n");
    ExpectFails(f.Args(f.dir / "run"), f.dir / "run", "missing.png");
  }
  {
    Tum f;
    const fs::path d = f.src / "depth" / "1.207.png";
    fs::resize_file(d, fs::file_size(d) / 2);
    ExpectFails(f.Args(f.dir / "run"), f.dir / "run", "1.207.png");
  }
  {
    Tum f;
    io::WritePng(f.src / "depth" / "1.095.png", ImageU8(kW, kH, 1, 20));
    ExpectFails(f.Args(f.dir / "run"), f.dir / "run", "1.095.png: bit depth");
  }
  {
    Tum f;
    WriteText(f.src / "groundtruth.txt", "0.9 0 0 0 0 0 0 1\n1.1 nan 0 0 0 0 0 1\n");
    ExpectFails(f.Args(f.dir / "run"), f.dir / "run", "groundtruth.txt");
  }
  {
    Tum f;
    WriteText(f.src / "groundtruth.txt", "0.9 0 0 0 0 0 0 1\n1.1 0 0 0 0 0 0.5 1\n");
    ExpectFails(f.Args(f.dir / "run"), f.dir / "run", "groundtruth.txt");
  }
  {
    Tum f;
    ExpectFails("tum " + f.src.string() + " --preset fr4 --run " + (f.dir / "run").string(),
                f.dir / "run", "--preset", 2);
    ExpectFails("tum " + f.src.string() + " --run " + (f.dir / "run").string(), f.dir / "run",
                "--camera", 2);
  }
}

TEST(ImportThreeDMatch, BadPoseShape) {
  ThreeDMatch f;
  WriteText(f.src / "seq-01" / "frame-000002.pose.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n");
  ExpectFails("3dmatch " + f.src.string() + " --quiet --run " + (f.dir / "run").string(),
              f.dir / "run", "frame-000002.pose.txt");
}

}  // namespace
}  // namespace semexp
