#pragma once

// Where the figures' virtual camera stands: a view that frames an axis-aligned
// box.
#include <Eigen/Core>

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

// Where the figures' camera looks from.
enum class CameraPlacement {
  kOblique,  // from above the box's (min x, min y) corner, 50° down, 45° horizontal field of view
  kTop,  // straight down from high above the centre (image up = world +y, right = +x), 10° field
         // of view, nearly orthographic
};

// The camera of `placement`, looking at the box centre and standing as close as keeps all 8
// corners inside the image with a small margin. An empty box frames the unit cube at the origin.
FigureView FrameBox(CameraPlacement placement, const Bounds& box, int width, int height);

}  // namespace semexp::render
