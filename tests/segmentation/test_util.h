#pragma once

#include <cmath>
#include <numbers>
#include <string>

#include "pipeline/core/camera.h"
#include "pipeline/core/image.h"
#include "pipeline/core/labels.h"
#include "pipeline/segmentation/noise_model.h"
#include "pipeline/io/segmentation_io.h"

namespace semexp::segmentation::testing {

inline const LabelSet& Ade20k() {
  static const LabelSet labels =
      LabelSet::Load(std::string(SEMEXP_SOURCE_DIR) + "/data/labels/ade20k150.csv");
  return labels;
}

inline NoiseModel DefaultModel() {
  return LoadNoiseModel(std::string(SEMEXP_SOURCE_DIR) + "/data/segmentation/synthetic.yaml",
                        Ade20k());
}

// 160 x 120, HFOV 60°: fx = fy = 80 / tan(30°).
inline PinholeCamera SmallCamera() {
  return PinholeCamera::FromHorizontalFov(160, 120, std::numbers::pi / 3);
}

// Raw depth of the plane n · p = n · p0 seen through `camera` (0 where behind the camera).
inline ImageU16 PlaneDepth(const PinholeCamera& camera, double nx, double nz, double z0) {
  ImageU16 depth(camera.width, camera.height);
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      const double rx = (x - camera.cx) / camera.fx;
      const double denom = nx * rx + nz;  // plane through (0, 0, z0) with normal (nx, 0, nz)
      const double z = nz * z0 / denom;
      depth.at(x, y) =
          z > 0 ? static_cast<uint16_t>(std::lround(z * camera.depth_scale)) : uint16_t{0};
    }
  }
  return depth;
}

inline ImageU8 Uniform(const PinholeCamera& camera, uint8_t value) {
  return ImageU8(camera.width, camera.height, 1, value);
}

inline double Conf(const FrameSegmentation& f, int x, int y) {
  return DecodeUnit(f.confidence.at(x, y));
}

}  // namespace semexp::segmentation::testing
