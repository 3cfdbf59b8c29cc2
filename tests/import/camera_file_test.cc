// Camera files of every kind the importers read.
#include <gtest/gtest.h>

#include "pipeline/core/error.h"
#include "pipeline/import/camera_file.h"
#include "tests/support/temp_dir.h"

namespace semexp::import {
namespace {

using testing::TempDir;
using testing::WriteText;

void ExpectIntrinsics(const PinholeCamera& c, int w, int h, double fx, double fy, double cx,
                      double cy) {
  EXPECT_EQ(c.width, w);
  EXPECT_EQ(c.height, h);
  EXPECT_DOUBLE_EQ(c.fx, fx);
  EXPECT_DOUBLE_EQ(c.fy, fy);
  EXPECT_DOUBLE_EQ(c.cx, cx);
  EXPECT_DOUBLE_EQ(c.cy, cy);
}

const char* kRos = R"(image_width: 640
image_height: 480
camera_name: kinect
camera_matrix:
  rows: 3
  cols: 3
  data: [517.3, 0, 318.6, 0, 516.5, 255.3, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [0, 0, 0, 0, 0]
)";

const char* kOpenCv = R"(%YAML:1.0
---
image_width: 320
image_height: 240
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 260.5, 0., 160.25, 0., 261., 120.5, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
)";

TEST(CameraFile, RosCalibration) {
  TempDir dir;
  WriteText(dir / "ros.yaml", kRos);
  PinholeCamera base;
  base.depth_scale = 1234;
  const PinholeCamera c = ReadCameraFile(dir / "ros.yaml", base);
  ExpectIntrinsics(c, 640, 480, 517.3, 516.5, 318.6, 255.3);
  EXPECT_EQ(c.depth_scale, 1234);  // intrinsics only
}

TEST(CameraFile, OpenCvFileStorage) {
  TempDir dir;
  WriteText(dir / "cv.yaml", kOpenCv);
  ExpectIntrinsics(ReadCameraFile(dir / "cv.yaml"), 320, 240, 260.5, 261, 160.25, 120.5);
}

TEST(CameraFile, OrbSlamSettings) {
  TempDir dir;
  WriteText(dir / "orb.yaml",
            "%YAML:1.0\nCamera.fx: 518.0\nCamera.fy: 519.0\nCamera.cx: 325.5\nCamera.cy: 253.5\n"
            "Camera.width: 640\nCamera.height: 480\nDepthMapFactor: 5000.0\n");
  ExpectIntrinsics(ReadCameraFile(dir / "orb.yaml"), 640, 480, 518, 519, 325.5, 253.5);
}

TEST(CameraFile, FlightYamlAndBareCameraBlock) {
  TempDir dir;
  WriteText(dir / "flight.yaml",
            "format: semexp-flight/1\n"
            "camera: {width: 160, height: 120, fx: 100.5, fy: 101, cx: 80, cy: 60,\n"
            "         depth_scale: 5000, min_range: 0.3, max_range: 5}\nlabel_set: ade20k150\n");
  ExpectIntrinsics(ReadCameraFile(dir / "flight.yaml"), 160, 120, 100.5, 101, 80, 60);
  WriteText(dir / "block.yaml", "{width: 160, height: 120, fx: 100, fy: 100, cx: 80, cy: 60}\n");
  ExpectIntrinsics(ReadCameraFile(dir / "block.yaml"), 160, 120, 100, 100, 80, 60);
}

std::string FieldOf(const fs::path& path) {
  try {
    ReadCameraFile(path);
  } catch (const Error& e) {
    return e.field();
  }
  return "no error";
}

// `text` written to dir/name, then the field ReadCameraFile names ("no error" if none).
std::string FieldOfText(const TempDir& dir, const std::string& name, const std::string& text) {
  WriteText(dir / name, text);
  return FieldOf(dir / name);
}

// `text` with the first `from` replaced by `to`.
std::string Edited(std::string text, const std::string& from, const std::string& to) {
  text.replace(text.find(from), from.size(), to);
  return text;
}

TEST(CameraFile, RefusesDistortionSkewAndMissingFields) {
  TempDir dir;
  EXPECT_EQ(
      FieldOfText(dir, "dist.yaml", Edited(kRos, "[0, 0, 0, 0, 0]", "[0.26, -0.9, 0, 0, 1.2]")),
      "distortion_coefficients");
  EXPECT_EQ(FieldOfText(dir, "cvdist.yaml",
                        Edited(kOpenCv, "[ 0., 0., 0., 0., 0. ]", "[ 0.1, 0., 0., 0., 0. ]")),
            "distortion_coefficients");
  EXPECT_EQ(FieldOfText(dir, "skew.yaml", Edited(kRos, "517.3, 0,", "517.3, 2,")), "camera_matrix");
  EXPECT_EQ(
      FieldOfText(dir, "nowidth.yaml", "camera: {height: 120, fx: 100, fy: 100, cx: 80, cy: 60}\n"),
      "camera.width");
  EXPECT_EQ(FieldOfText(dir, "other.yaml", "foo: 1\n"), "fx");
  EXPECT_EQ(FieldOf(dir / "missing.yaml"), "");
  EXPECT_NE(FieldOfText(dir, "bad.yaml", "%YAML:1.0\ncamera_matrix: [1, 2\n"), "no error");
}

// Sizes beyond int (UB in the cast), rows × cols beyond int, and a matrix whose data does not
// match rows × cols: each one line naming the field.
TEST(CameraFile, HugeIntegersAndMalformedMatricesNameTheField) {
  TempDir dir;
  EXPECT_EQ(FieldOfText(dir, "wide.yaml", Edited(kRos, "image_width: 640", "image_width: 1e300")),
            "image_width");
  EXPECT_EQ(FieldOfText(
                dir, "rows.yaml",
                Edited(Edited(kRos, "rows: 3", "rows: 1073741824"), "cols: 3", "cols: 1073741824")),
            "camera_matrix");
  EXPECT_EQ(
      FieldOfText(dir, "tall.yaml", Edited(kOpenCv, "image_height: 240", "image_height: 3e9")),
      "image_height");
  EXPECT_EQ(FieldOfText(dir, "cvshape.yaml", Edited(kOpenCv, "   cols: 3", "   cols: 4")),
            "camera_matrix");
  EXPECT_EQ(
      FieldOfText(dir, "block.yaml", "width: 4e12\nheight: 3\nfx: 2.5\nfy: 2.5\ncx: 2\ncy: 1.5\n"),
      "width");

  // tests/fuzz/regressions/camera, found while OpenCV's FileStorage read these files: a document
  // that is not a mapping (cv::Exception from operator[]), a parse that threw std::length_error,
  // and a matrix whose size claimed billions (allocated and cleared). yaml-cpp reads them now.
  EXPECT_EQ(FieldOfText(dir, "scalar.yml", "%YAML:1.0\n--f-"), "");
  EXPECT_EQ(FieldOfText(dir, "list.yml", "%YAML:1.0\n- 1\n- 2\n"), "");
  EXPECT_EQ(FieldOfText(dir, "length.yml",
                        "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
                        "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d \n"
                        "dat a : [ 525., 0., 319.5, 0., 525., 239.5, 0., 0., 1. ]\n"
                        "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n"
                        "   : 1\n   cols: 5\n   dt: ., 0., 0., 0. ]\n"),
            "camera_matrix.data");
  EXPECT_EQ(FieldOfText(dir, "claims.yml", Edited(kOpenCv, "   rows: 1", "   rows: 1073741824")),
            "distortion_coefficients");
}

}  // namespace
}  // namespace semexp::import
