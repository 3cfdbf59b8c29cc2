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

TEST(CameraFile, RefusesDistortionSkewAndMissingFields) {
  TempDir dir;
  std::string ros = kRos;
  ros.replace(ros.find("[0, 0, 0, 0, 0]"), 15, "[0.26, -0.9, 0, 0, 1.2]");
  WriteText(dir / "dist.yaml", ros);
  EXPECT_EQ(FieldOf(dir / "dist.yaml"), "distortion_coefficients");

  std::string cv = kOpenCv;
  cv.replace(cv.find("[ 0., 0., 0., 0., 0. ]"), 22, "[ 0.1, 0., 0., 0., 0. ]");
  WriteText(dir / "cvdist.yaml", cv);
  EXPECT_EQ(FieldOf(dir / "cvdist.yaml"), "distortion_coefficients");

  std::string skew = kRos;
  skew.replace(skew.find("517.3, 0,"), 9, "517.3, 2,");
  WriteText(dir / "skew.yaml", skew);
  EXPECT_EQ(FieldOf(dir / "skew.yaml"), "camera_matrix");

  WriteText(dir / "nowidth.yaml", "camera: {height: 120, fx: 100, fy: 100, cx: 80, cy: 60}\n");
  EXPECT_EQ(FieldOf(dir / "nowidth.yaml"), "camera.width");
  WriteText(dir / "other.yaml", "foo: 1\n");
  EXPECT_EQ(FieldOf(dir / "other.yaml"), "fx");
  EXPECT_EQ(FieldOf(dir / "missing.yaml"), "");
  WriteText(dir / "bad.yaml", "%YAML:1.0\ncamera_matrix: [1, 2\n");
  EXPECT_NE(FieldOf(dir / "bad.yaml"), "no error");
}

// Sizes beyond int (UB in the cast), rows × cols beyond int, and an OpenCV matrix whose data does
// not match rows × cols (cv::Exception from OpenCV): each one line naming the field.
TEST(CameraFile, HugeIntegersAndMalformedMatricesNameTheField) {
  TempDir dir;
  std::string ros = kRos;
  ros.replace(ros.find("image_width: 640"), 16, "image_width: 1e300");
  WriteText(dir / "wide.yaml", ros);
  EXPECT_EQ(FieldOf(dir / "wide.yaml"), "image_width");

  ros = kRos;
  ros.replace(ros.find("rows: 3"), 7, "rows: 1073741824");
  ros.replace(ros.find("cols: 3"), 7, "cols: 1073741824");
  WriteText(dir / "rows.yaml", ros);
  EXPECT_EQ(FieldOf(dir / "rows.yaml"), "camera_matrix");

  std::string cv = kOpenCv;
  cv.replace(cv.find("image_height: 240"), 17, "image_height: 3e9");
  WriteText(dir / "tall.yaml", cv);
  EXPECT_EQ(FieldOf(dir / "tall.yaml"), "image_height");

  cv = kOpenCv;
  cv.replace(cv.find("   cols: 3"), 10, "   cols: 4");
  WriteText(dir / "cvshape.yaml", cv);
  EXPECT_EQ(FieldOf(dir / "cvshape.yaml"), "camera_matrix");

  WriteText(dir / "block.yaml", "width: 4e12\nheight: 3\nfx: 2.5\nfy: 2.5\ncx: 2\ncy: 1.5\n");
  EXPECT_EQ(FieldOf(dir / "block.yaml"), "width");

  // tests/fuzz/regressions/camera, found while OpenCV's FileStorage read these files: a document
  // that is not a mapping (cv::Exception from operator[]), a parse that threw std::length_error,
  // and a matrix whose cols claimed billions (allocated and cleared). yaml-cpp reads them now.
  WriteText(dir / "scalar.yml", "%YAML:1.0\n--f-");
  EXPECT_EQ(FieldOf(dir / "scalar.yml"), "");
  WriteText(dir / "list.yml", "%YAML:1.0\n- 1\n- 2\n");
  EXPECT_EQ(FieldOf(dir / "list.yml"), "");
  WriteText(dir / "length.yml",
            "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
            "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d \n"
            "dat a : [ 525., 0., 319.5, 0., 525., 239.5, 0., 0., 1. ]\n"
            "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   : 1\n"
            "   cols: 5\n   dt: ., 0., 0., 0. ]\n");
  EXPECT_EQ(FieldOf(dir / "length.yml"), "camera_matrix.data");
  cv = kOpenCv;
  cv.replace(cv.find("   rows: 1"), 10, "   rows: 1073741824");
  WriteText(dir / "claims.yml", cv);
  EXPECT_EQ(FieldOf(dir / "claims.yml"), "distortion_coefficients");
}

}  // namespace
}  // namespace semexp::import
