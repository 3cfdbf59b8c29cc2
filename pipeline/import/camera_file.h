#pragma once

#include <filesystem>

#include "pipeline/core/camera.h"

namespace semexp::import {

namespace fs = std::filesystem;

// Reads the intrinsics (width, height, fx, fy, cx, cy) of a camera file into `base`, keeping its
// depth_scale and ranges. The kind is recognised from the content:
//   - OpenCV FileStorage YAML (first line `%YAML:1.0`): `camera_matrix: !!opencv-matrix` with
//     `image_width`/`image_height`, or ORB-SLAM style `Camera.fx` ... `Camera.width`;
//   - ROS calibration YAML: `image_width`, `image_height`, `camera_matrix: {rows, cols, data}`;
//   - a semexp flight.yaml (or its `camera:` block alone): `camera: {width, height, fx, ...}`.
// Images are not undistorted, so non-zero distortion coefficients are an error (the map would be
// silently bent); a matrix with skew or a bottom row other than 0 0 1 is an error too.
PinholeCamera ReadCameraFile(const fs::path& path, PinholeCamera base = {});

}  // namespace semexp::import
