#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>

namespace semexp {

// Pinhole depth camera with the flight.yaml camera block's fields (schemas/flight.md). Pixel (u, v) has
// its centre at integer coordinates, as in OpenCV and TUM: a point p_C projects to
// u = fx * x / z + cx, v = fy * y / z + cy.
struct PinholeCamera {
  int width = 640;                // image width in pixels
  int height = 480;               // image height in pixels
  double fx = 554.2562584220408;  // focal length in pixels along x (HFOV 60° at width 640)
  double fy = 554.2562584220408;  // focal length in pixels along y
  double cx = 320.0;              // principal point x in pixels
  double cy = 240.0;              // principal point y in pixels
  double depth_scale = 5000;      // depth PNG value per metre (TUM/Kinect: 5000)
  double min_range = 0.3;         // depth below this (metres) is not used by the mapping stages
  double max_range = 5.0;         // sensor range in metres (mapping, gains)

  // Square pixels, principal point at the image centre, horizontal field of view in radians.
  static PinholeCamera FromHorizontalFov(int width, int height, double hfov_rad);

  double HorizontalFov() const;  // radians
  double VerticalFov() const;    // radians

  // The point in the camera frame at pixel (u, v) with z-depth z.
  Eigen::Vector3d Backproject(double u, double v, double z) const {
    return {(u - cx) * z / fx, (v - cy) * z / fy, z};
  }
  // Pixel coordinates of p_C (p_C.z() must be > 0).
  Eigen::Vector2d Project(const Eigen::Vector3d& p_C) const {
    return {fx * p_C.x() / p_C.z() + cx, fy * p_C.y() / p_C.z() + cy};
  }

  // Throws Error(file, "camera.<field>", ...) for a value no camera can have.
  void Check(const std::string& file) const;
};

// Metres → the 16-bit depth value a depth image stores (value = metres × depth_scale, rounded;
// 0 for no data: non-finite, not positive, or beyond 65535 / depth_scale).
uint16_t EncodeDepth(float metres, double depth_scale);

}  // namespace semexp
