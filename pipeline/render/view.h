#pragma once

// Where the figures' virtual camera stands: a view that frames an axis-aligned
// box.
#include <Eigen/Core>
#include <string>

#include "pipeline/core/camera.h"
#include "pipeline/core/pose.h"

namespace semexp::render {

// An axis-aligned box in the world frame.
struct Bounds {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(1e300);   // smallest corner
  Eigen::Vector3d max = Eigen::Vector3d::Constant(-1e300);  // largest corner

  void Extend(const Eigen::Vector3d& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  bool empty() const { return (min.array() > max.array()).any(); }
  Eigen::Vector3d centre() const { return 0.5 * (min + max); }
  double diagonal() const { return empty() ? 0.0 : (max - min).norm(); }
};

// A camera, its pose and clip range for Renderer::Render.
struct FigureView {
  PinholeCamera camera;                     // intrinsics of the image size
  Transform T_W_C = Transform::Identity();  // camera pose, optical axes
  double near_clip = 0.01;                  // metres along the optical axis
  double far_clip = 100.0;                  // metres along the optical axis
};

// "oblique": from above the box's (min x, min y) corner, 50° down, 45°
// horizontal field of view; "top": straight down from high above the centre
// (image up = world +y, right = +x) with a 10° field of view, nearly
// orthographic. Either way the camera looks at the box centre and stands as
// close as keeps all 8 corners inside the image with a small margin. An empty
// box frames the unit cube at the origin. Throws UsageError for another `view`.
FigureView FrameBox(const std::string& view, const Bounds& box, int width, int height);

}  // namespace semexp::render
