// 3DMatch intrinsics and pose files.
#include <gtest/gtest.h>

#include "pipeline/core/error.h"
#include "pipeline/import/threedmatch.h"
#include "tests/support/temp_dir.h"

namespace semexp::import {
namespace {

using testing::TempDir;
using testing::WriteText;

// A 90° turn about z and a translation, in the files' tab-separated scientific style.
const char* kPose =
    " 0.00000000e+00\t -1.00000000e+00\t  0.00000000e+00\t  1.50000000e+00\t\n"
    " 1.00000000e+00\t  0.00000000e+00\t  0.00000000e+00\t -2.00000000e+00\t\n"
    " 0.00000000e+00\t  0.00000000e+00\t  1.00000000e+00\t  3.00000000e-01\t\n"
    " 0.00000000e+00\t  0.00000000e+00\t  0.00000000e+00\t  1.00000000e+00\t\n";

std::string FieldOf(const fs::path& path) {
  try {
    ReadThreeDMatchPose(path);
  } catch (const Error& e) {
    return e.field();
  }
  return "no error";
}

TEST(ThreeDMatch, PoseRowsAreCameraToWorld) {
  TempDir dir;
  WriteText(dir / "p.txt", kPose);
  const Transform T_W_C = ReadThreeDMatchPose(dir / "p.txt");
  EXPECT_TRUE(T_W_C.translation().isApprox(Eigen::Vector3d(1.5, -2, 0.3)));
  // Camera x axis maps to world y (column 0 of the rows above).
  EXPECT_TRUE((T_W_C.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY()));
  EXPECT_TRUE((T_W_C * Eigen::Vector3d(1, 0, 0)).isApprox(Eigen::Vector3d(1.5, -1, 0.3)));
}

TEST(ThreeDMatch, PoseRefusesWrongShapeNonFiniteAndNonRigid) {
  TempDir dir;
  const std::string pose = kPose;
  WriteText(dir / "rows3.txt", pose.substr(0, pose.rfind('\n', pose.size() - 2) + 1));
  EXPECT_EQ(FieldOf(dir / "rows3.txt"), "rows");
  WriteText(dir / "short.txt", "1 0 0 0\n0 1 0\n0 0 1 0\n0 0 0 1\n");
  EXPECT_EQ(FieldOf(dir / "short.txt"), "row 2");
  WriteText(dir / "nan.txt", "1 0 0 nan\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  EXPECT_EQ(FieldOf(dir / "nan.txt"), "line 1");
  WriteText(dir / "inf.txt", "1 0 0 0\n0 1 0 0\n0 0 1 -inf\n0 0 0 1\n");
  EXPECT_EQ(FieldOf(dir / "inf.txt"), "line 3");
  WriteText(dir / "scaled.txt", "2 0 0 0\n0 2 0 0\n0 0 2 0\n0 0 0 1\n");
  EXPECT_EQ(FieldOf(dir / "scaled.txt"), "rotation");
  WriteText(dir / "mirror.txt", "-1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  EXPECT_EQ(FieldOf(dir / "mirror.txt"), "rotation");
  WriteText(dir / "proj.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 1 1\n");
  EXPECT_EQ(FieldOf(dir / "proj.txt"), "row 4");
  EXPECT_EQ(FieldOf(dir / "missing.txt"), "");
}

TEST(ThreeDMatch, PoseWithSixDigitsIsReorthonormalised) {
  TempDir dir;
  // A real-looking rotation printed to 6 digits.
  WriteText(dir / "p.txt",
            "0.313181 0.309473 -0.897856 1.973046\n-0.087391 -0.932015 -0.351729 1.125734\n"
            "-0.945665 0.188620 -0.264844 0.309820\n0 0 0 1\n");
  const Transform T = ReadThreeDMatchPose(dir / "p.txt");
  EXPECT_TRUE((T.linear().transpose() * T.linear()).isApprox(Eigen::Matrix3d::Identity(), 1e-12));
  EXPECT_NEAR(T.linear()(0, 0), 0.313181, 1e-5);
}

TEST(ThreeDMatch, Intrinsics) {
  TempDir dir;
  WriteText(dir / "k.txt",
            " 5.70342205e+02\t  0.00000000e+00\t  3.20000000e+02\t\n"
            " 0.00000000e+00\t  5.70342205e+02\t  2.40000000e+02\t\n"
            " 0.00000000e+00\t  0.00000000e+00\t  1.00000000e+00\t\n");
  const PinholeCamera c = ReadThreeDMatchIntrinsics(dir / "k.txt");
  EXPECT_DOUBLE_EQ(c.fx, 570.342205);
  EXPECT_DOUBLE_EQ(c.fy, 570.342205);
  EXPECT_DOUBLE_EQ(c.cx, 320);
  EXPECT_DOUBLE_EQ(c.cy, 240);
  WriteText(dir / "k4.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  EXPECT_THROW(ReadThreeDMatchIntrinsics(dir / "k4.txt"), Error);
}

TEST(ThreeDMatch, SyntheticStamps) {
  EXPECT_DOUBLE_EQ(ThreeDMatchStamp(1, 0, 30), 1000);
  EXPECT_DOUBLE_EQ(ThreeDMatchStamp(2, 30, 30), 2001);
  EXPECT_NEAR(ThreeDMatchStamp(1, 422, 30), 1014.0666667, 1e-6);
}

}  // namespace
}  // namespace semexp::import
