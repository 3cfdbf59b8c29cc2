#pragma once

#include <Eigen/Geometry>

namespace semexp {

// Rigid transforms carry their frames in their names: T_W_C maps points of frame C (camera) into
// frame W (world): p_W = T_W_C * p_C. Frames used here:
//   W  world, z up.
//   C  camera optical frame: x right, y down, z forward (TUM, OpenCV).
//   B  body: x forward, y left, z up; the camera looks along body x.
using Transform = Eigen::Isometry3d;

// A transform from a translation and a (unit) quaternion in TUM's order.
inline Transform MakeTransform(const Eigen::Vector3d& t, const Eigen::Quaterniond& q) {
  Transform T = Transform::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = t;
  return T;
}

// The fixed rotation from the camera optical frame to the body frame: optical z = body x,
// optical x = -body y, optical y = -body z.
inline Eigen::Matrix3d R_B_C() {
  Eigen::Matrix3d R;
  R << 0, 0, 1,  //
      -1, 0, 0,  //
      0, -1, 0;
  return R;
}

// T_W_C of a camera at `position` with heading `yaw` (radians about world z), pitch and roll 0:
// the view model of the planner (schemas/options.md).
inline Transform CameraFromYaw(const Eigen::Vector3d& position, double yaw) {
  Transform T_W_C = Transform::Identity();
  T_W_C.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R_B_C();
  T_W_C.translation() = position;
  return T_W_C;
}

}  // namespace semexp
