#pragma once

// Annotated world-frame point clouds (schemas/cloud.md): depth pixels back-projected with their
// segmentation, and the label-safe downsampling of them. Their PCD files are pipeline/io/pcd.h.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "pipeline/core/camera.h"
#include "pipeline/core/image.h"
#include "pipeline/core/labels.h"
#include "pipeline/core/pose.h"
#include "pipeline/segmentation/frame_segmentation.h"

namespace semexp::cloud {

// One back-projected depth pixel. Labels use the label images' convention: class id + 1,
// 0 = none (no segmentation, or a far point kept only to carve free space).
struct AnnotatedPoint {
  Eigen::Vector3f p_W = Eigen::Vector3f::Zero();  // world frame, metres
  uint32_t label = 0;                             // class id + 1, 0 = none
  float confidence = 0;                           // of `label`, 0..1
  std::array<uint32_t, 2> label_alt{};            // ranks 2..3 (top-k), 0 = none
  std::array<float, 2> confidence_alt{};          // their probabilities
};

// The points of one frame with the camera pose they were seen from (the PCD VIEWPOINT: rays for
// free-space carving start at T_W_C.translation()).
struct AnnotatedCloud {
  Transform T_W_C = Transform::Identity();
  bool has_topk = false;  // label_alt / confidence_alt are meaningful (and written)
  std::vector<AnnotatedPoint> points;
};

// Options of semexp-annotate. Ranges come from the flight's camera (flight.yaml min/max_range).
// Depth beyond max_range: kCarve keeps the point with label 0 and confidence 0, so fusion can
// carve free space along the ray up to max range (as OctoMap's insertPointCloud with maxrange
// does); kDrop drops it. Depth 0 and depth < min_range are always dropped.
enum class FarPoints { kCarve, kDrop };

struct AnnotateOptions {
  FarPoints far = FarPoints::kCarve;
  // Label-safe voxel downsampling: voxel edge in metres, 0 = off (see VoxelDownsample).
  double downsample = 0;

  // Throws UsageError naming the option (--downsample).
  void Check() const;
};

// Back-projects every valid depth pixel (raw 16-bit values, metres = value / depth_scale) into the
// world frame, row-major over pixels (v, then u). With `seg`, points take its rank-1 label and
// confidence, and ranks 2..3 when it has top-k images; far points never carry a label.
// `depth` and `seg` must match the camera's size (Error naming "depth" / "segmentation").
AnnotatedCloud Backproject(const PinholeCamera& camera, const Transform& T_W_C,
                           const ImageU16& depth, const segmentation::FrameSegmentation* seg,
                           const AnnotateOptions& options);

// Label-safe voxel downsampling (the authors' VoxelGrid averaged packed label colours into
// colours of no class). Per voxel (key = floor(p / voxel_size)) the class with the largest summed
// confidence wins (ties: more points, then the smaller label); the output point is the mean
// position and mean confidence of that class's points only. With top-k, ranks 2..3 are the two
// other classes with the largest mean probability over those points. Output sorted by voxel key.
AnnotatedCloud VoxelDownsample(const AnnotatedCloud& cloud, double voxel_size);

}  // namespace semexp::cloud
