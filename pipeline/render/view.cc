#include "pipeline/render/view.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace semexp::render {

FigureView FrameBox(CameraPlacement placement, const Bounds& box_in, int width, int height) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  Bounds box = box_in;
  if (box.empty()) {
    box.Extend(Eigen::Vector3d::Constant(-0.5));
    box.Extend(Eigen::Vector3d::Constant(0.5));
  }
  Eigen::Vector3d forward;
  Eigen::Vector3d right;
  double hfov = 0;
  if (placement == CameraPlacement::kOblique) {
    const double down = 50 * kDeg;
    const double azimuth = 45 * kDeg;  // looking towards +x +y
    forward = Eigen::Vector3d(std::cos(azimuth) * std::cos(down),
                              std::sin(azimuth) * std::cos(down), -std::sin(down));
    right = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
    hfov = 45 * kDeg;
  } else {
    forward = -Eigen::Vector3d::UnitZ();
    right = Eigen::Vector3d::UnitX();
    hfov = 10 * kDeg;
  }
  FigureView out;
  out.camera = PinholeCamera::FromHorizontalFov(width, height, hfov);
  Eigen::Matrix3d R_W_C;
  R_W_C.col(0) = right;
  R_W_C.col(1) = forward.cross(right);  // image y down
  R_W_C.col(2) = forward;

  // Distance from the centre such that every corner q (camera axes, relative to
  // the centre) satisfies |q.x| <= tan_x (q.z + d) and |q.y| <= tan_y (q.z +
  // d).
  constexpr double kMargin = 0.94;
  const double tan_x = kMargin * (0.5 * width) / out.camera.fx;
  const double tan_y = kMargin * (0.5 * height) / out.camera.fy;
  const Eigen::Vector3d c = box.centre();
  double distance = 0;
  double depth_min = 1e300;
  double depth_max = -1e300;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d p((i & 1) != 0 ? box.max.x() : box.min.x(),
                            (i & 2) != 0 ? box.max.y() : box.min.y(),
                            (i & 4) != 0 ? box.max.z() : box.min.z());
    const Eigen::Vector3d q = R_W_C.transpose() * (p - c);
    distance =
        std::max({distance, std::abs(q.x()) / tan_x - q.z(), std::abs(q.y()) / tan_y - q.z()});
    depth_min = std::min(depth_min, q.z());
    depth_max = std::max(depth_max, q.z());
  }
  out.T_W_C.linear() = R_W_C;
  out.T_W_C.translation() = c - forward * distance;
  const double pad = 0.05 * box.diagonal() + 1e-3;
  out.near_clip = std::max(1e-3, distance + depth_min - pad);
  out.far_clip = distance + depth_max + pad;
  return out;
}

}  // namespace semexp::render
