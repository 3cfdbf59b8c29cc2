#include "pipeline/io/trajectory.h"

#include <gtest/gtest.h>

#include <cmath>

#include "pipeline/core/error.h"
#include "tests/support/temp_dir.h"

namespace semexp::io {
namespace {

using semexp::testing::TempDir;
using semexp::testing::WriteText;

// The message of the Error that reading `text` as a trajectory throws ("" if none).
std::string ErrorOf(const std::string& text) {
  TempDir dir;
  WriteText(dir / "t.txt", text);
  try {
    ReadTumTrajectory(dir / "t.txt");
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    return e.what();
  }
  return "";
}

TEST(Trajectory, ReadsPosesWithCommentsAndCommas) {
  TempDir dir;
  WriteText(dir / "t.txt",
            "# timestamp tx ty tz qx qy qz qw\n"
            "0.5 1 2 3 0 0 0 1\n"
            "\n"
            "1.0,4,5,6,0,0,0.7071067811865476,0.7071067811865476\n");
  const auto poses = ReadTumTrajectory(dir / "t.txt");
  ASSERT_EQ(poses.size(), 2U);
  EXPECT_EQ(poses[0].timestamp, "0.5");
  EXPECT_DOUBLE_EQ(poses[1].time, 1.0);
  EXPECT_TRUE(poses[1].T_W_C.translation().isApprox(Eigen::Vector3d(4, 5, 6)));
  // 90° about z maps x to y.
  EXPECT_TRUE(
      (poses[1].T_W_C.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY()));
}

TEST(Trajectory, RejectsBadLinesNamingFileAndLine) {
  EXPECT_NE(ErrorOf("0 1 2 3 0 0 0 1\n1 nan 0 0 0 0 0 1\n")
                .find("t.txt: line 2 tx: expected a finite number"),
            std::string::npos);
  EXPECT_NE(ErrorOf("0 1 2 3 0 0 0 2\n").find("line 1 qx qy qz qw: expected a unit quaternion"),
            std::string::npos);
  EXPECT_NE(ErrorOf("0 1 2 3 0 0 1\n").find("line 1: expected 8 columns"), std::string::npos);
  EXPECT_NE(ErrorOf("1 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n")
                .find("line 2 timestamp: timestamps must increase"),
            std::string::npos);
  EXPECT_NE(ErrorOf("# only a comment\n").find("no poses"), std::string::npos);
}

TEST(Trajectory, FormatsCanonicalLines) {
  const Transform T = MakeTransform({1, -2, 0.5}, Eigen::Quaterniond(-1, 0, 0, 0));
  EXPECT_EQ(FormatTumLine("0.200000", T),
            "0.200000 1.000000 -2.000000 0.500000 0.000000000 0.000000000 0.000000000 1.000000000");
  EXPECT_EQ(FormatTimestamp(1.2), "1.200000");
}

}  // namespace
}  // namespace semexp::io
