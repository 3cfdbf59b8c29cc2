#include "pipeline/core/camera.h"

#include <cmath>

#include "pipeline/core/error.h"

namespace semexp {

PinholeCamera PinholeCamera::FromHorizontalFov(int width, int height, double hfov_rad) {
  PinholeCamera camera;
  camera.width = width;
  camera.height = height;
  camera.fx = 0.5 * width / std::tan(0.5 * hfov_rad);
  camera.fy = camera.fx;
  camera.cx = 0.5 * width;
  camera.cy = 0.5 * height;
  return camera;
}

double PinholeCamera::HorizontalFov() const { return 2.0 * std::atan(0.5 * width / fx); }
double PinholeCamera::VerticalFov() const { return 2.0 * std::atan(0.5 * height / fy); }

void PinholeCamera::Check(const std::string& file) const {
  auto positive = [&](double value, const char* field) {
    Require(std::isfinite(value) && value > 0, file, std::string("camera.") + field,
            "expected a finite value > 0, got " + std::to_string(value));
  };
  Require(width > 0 && width <= 16384, file, "camera.width", "expected 1..16384");
  Require(height > 0 && height <= 16384, file, "camera.height", "expected 1..16384");
  positive(fx, "fx");
  positive(fy, "fy");
  Require(std::isfinite(cx), file, "camera.cx", "expected a finite value");
  Require(std::isfinite(cy), file, "camera.cy", "expected a finite value");
  positive(depth_scale, "depth_scale");
  Require(std::isfinite(min_range) && min_range >= 0, file, "camera.min_range",
          "expected a finite value >= 0");
  Require(std::isfinite(max_range) && max_range > min_range, file, "camera.max_range",
          "expected a finite value > min_range");
}

uint16_t EncodeDepth(float metres, double depth_scale) {
  if (!std::isfinite(metres) || metres <= 0) return 0;
  const double value = std::round(static_cast<double>(metres) * depth_scale);
  if (value < 1 || value > 65535) return 0;
  return static_cast<uint16_t>(value);
}

}  // namespace semexp
