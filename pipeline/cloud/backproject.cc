#include <cmath>
#include <string>

#include "pipeline/cloud/cloud.h"
#include "pipeline/core/error.h"

namespace semexp::cloud {
namespace {

std::string Size(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

template <typename ImageT>
void RequireSize(const ImageT& image, int channels, const PinholeCamera& camera,
                 const std::string& what) {
  Require(image.SameSize(camera.width, camera.height) && image.channels == channels, "", what,
          "expected " + Size(camera.width, camera.height) + " with " + std::to_string(channels) +
              " channel(s) (the camera), got " + Size(image.width, image.height) + " with " +
              std::to_string(image.channels));
}

}  // namespace

void AnnotateOptions::Check() const {
  // Finer than a millimetre would only copy the cloud (and overflow voxel keys far out).
  if (!std::isfinite(downsample) ||
      !(downsample == 0 || (downsample >= 0.001 && downsample <= 10))) {
    throw UsageError("--downsample", "expected 0 (off) or a voxel size of 0.001..10 m");
  }
}

AnnotatedCloud Backproject(const PinholeCamera& camera, const Transform& T_W_C,
                           const ImageU16& depth, const segmentation::FrameSegmentation* seg,
                           const AnnotateOptions& options) {
  RequireSize(depth, 1, camera, "depth");
  const bool topk = seg != nullptr && !seg->topk_class.empty();
  if (seg != nullptr) {
    RequireSize(seg->labels, 1, camera, "segmentation labels");
    RequireSize(seg->confidence, 1, camera, "segmentation confidence");
    if (topk) {
      RequireSize(seg->topk_class, segmentation::kTopK, camera, "segmentation topk_class");
      RequireSize(seg->topk_prob, segmentation::kTopK, camera, "segmentation topk_prob");
    }
  }

  AnnotatedCloud cloud;
  cloud.T_W_C = T_W_C;
  cloud.has_topk = topk;
  cloud.points.reserve(depth.data.size());
  const bool carve = options.far == FarPoints::kCarve;
  // p_W = R (z · ray_C) + t with ray_C = ((u - cx) / fx, (v - cy) / fy, 1): the world-frame ray
  // is linear in the pixel, so each pixel costs a few multiply-adds (in double, then rounded).
  const Eigen::Matrix3d R = T_W_C.rotation();
  const Eigen::Vector3d t = T_W_C.translation();
  for (int v = 0; v < depth.height; ++v) {
    const Eigen::Vector3d row_W = R.col(2) + ((v - camera.cy) / camera.fy) * R.col(1);
    for (int u = 0; u < depth.width; ++u) {
      const uint16_t raw = depth.at(u, v);
      if (raw == 0) continue;
      const double z = raw / camera.depth_scale;
      if (z < camera.min_range) continue;
      const bool far = z > camera.max_range;
      if (far && !carve) continue;
      const Eigen::Vector3d ray_W = row_W + ((u - camera.cx) / camera.fx) * R.col(0);
      AnnotatedPoint& p = cloud.points.emplace_back();
      p.p_W = (t + z * ray_W).cast<float>();
      if (seg == nullptr || far) continue;
      p.label = seg->labels.at(u, v);
      p.confidence = segmentation::DecodeUnit(seg->confidence.at(u, v));
      if (!topk) continue;
      for (int k = 1; k < segmentation::kTopK; ++k) {
        p.label_alt[k - 1] = seg->topk_class.at(u, v, k);
        p.confidence_alt[k - 1] = segmentation::DecodeUnit(seg->topk_prob.at(u, v, k));
      }
    }
  }
  return cloud;
}

}  // namespace semexp::cloud
