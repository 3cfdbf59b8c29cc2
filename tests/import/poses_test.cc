// Pose interpolation, checked against values worked out by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "pipeline/import/poses.h"

namespace semexp::import {
namespace {

Transform Yaw(double yaw, const Eigen::Vector3d& t) {
  return MakeTransform(t, Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())));
}

const double kPi = std::numbers::pi;

std::vector<StampedPose> TwoPoses() {
  return {{10.0, Yaw(0, {0, 0, 0})}, {11.0, Yaw(kPi / 2, {2, 0, 4})}};
}

TEST(InterpolatePose, LinearPositionSlerpRotation) {
  const auto T = InterpolatePose(TwoPoses(), 10.25);
  ASSERT_TRUE(T);
  // A quarter of the way: position (0.5, 0, 1), yaw 90° / 4 = 22.5°.
  EXPECT_TRUE(T->translation().isApprox(Eigen::Vector3d(0.5, 0, 1), 1e-12));
  const Eigen::AngleAxisd aa(T->linear());
  EXPECT_NEAR(aa.angle(), kPi / 8, 1e-12);
  EXPECT_NEAR(std::abs(aa.axis().z()), 1, 1e-12);
  EXPECT_TRUE(T->linear().isApprox(Yaw(kPi / 8, {0, 0, 0}).linear(), 1e-12));
}

TEST(InterpolatePose, ExactStampsReturnThePose) {
  const auto poses = TwoPoses();
  EXPECT_TRUE(InterpolatePose(poses, 10.0)->isApprox(poses[0].T));
  EXPECT_TRUE(InterpolatePose(poses, 11.0)->isApprox(poses[1].T));
}

TEST(InterpolatePose, OutsideTheRangeOrEmptyIsNothing) {
  EXPECT_FALSE(InterpolatePose(TwoPoses(), 9.999));
  EXPECT_FALSE(InterpolatePose(TwoPoses(), 11.001));
  EXPECT_FALSE(InterpolatePose({}, 1.0));
  EXPECT_FALSE(InterpolatePose(TwoPoses(), std::nan("")));
}

TEST(InterpolatePose, MaxGap) {
  auto poses = TwoPoses();
  poses.push_back({11.25, Yaw(kPi / 2, {3, 0, 4})});
  EXPECT_FALSE(InterpolatePose(poses, 10.5, 0.5));     // neighbours 1 s apart
  const auto T = InterpolatePose(poses, 11.125, 0.5);  // neighbours 0.25 s apart
  ASSERT_TRUE(T);
  EXPECT_TRUE(T->translation().isApprox(Eigen::Vector3d(2.5, 0, 4), 1e-12));
  EXPECT_TRUE(InterpolatePose(poses, 10.0, 0.5));  // an exact stamp needs no neighbours
}

TEST(InterpolatePose, ShortArc) {
  // 350° → 10° about z: halfway is 0°, not 180°.
  const std::vector<StampedPose> poses = {{0, Yaw(-kPi / 18, {0, 0, 0})},
                                          {1, Yaw(kPi / 18, {0, 0, 0})}};
  EXPECT_TRUE(InterpolatePose(poses, 0.5)->linear().isApprox(Eigen::Matrix3d::Identity(), 1e-12));
}

}  // namespace
}  // namespace semexp::import
