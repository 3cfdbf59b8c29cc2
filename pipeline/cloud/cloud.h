#pragma once

// Annotated world-frame point clouds (DESIGN §4 "Annotated cloud", schemas/cloud.md): what
// semexp-annotate writes to RUN/clouds/<ts>.pcd and semexp-fuse reads.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/core/camera.h"
#include "pipeline/core/image.h"
#include "pipeline/core/labels.h"
#include "pipeline/core/pose.h"
#include "pipeline/segmentation/segmentation_io.h"

namespace semexp::cloud {

namespace fs = std::filesystem;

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

// How a PCD stores its points (its DATA line). binary_compressed is PCL's: the points field by
// field (all x, then all y, ...), LZF-compressed; a full frame shrinks ~3x.
enum class PcdData { kBinary, kBinaryCompressed };

// Options of semexp-annotate. Ranges come from the flight's camera (flight.yaml min/max_range).
struct AnnotateOptions {
  // Depth beyond max_range: "carve" keeps the point with label 0 and confidence 0, so fusion can
  // carve free space along the ray up to max range (as OctoMap's insertPointCloud with maxrange
  // does); "drop" drops it. Depth 0 and depth < min_range are always dropped.
  std::string far = "carve";
  // Label-safe voxel downsampling: voxel edge in metres, 0 = off (see VoxelDownsample).
  double downsample = 0;
  // DATA of the written PCDs: "binary_compressed" (disk: ~1/3) or "binary".
  std::string pcd_data = "binary_compressed";

  bool CarveFar() const { return far == "carve"; }
  PcdData Data() const {
    return pcd_data == "binary" ? PcdData::kBinary : PcdData::kBinaryCompressed;
  }
  // Throws UsageError naming the option (--far, --downsample, --pcd-data).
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

// Writes PCDs (fields x y z rgb label confidence [label_2 confidence_2 label_3 confidence_3],
// VIEWPOINT = T_W_C, DATA `data`) atomically. `rgb` is the class colour from `labels`, white for
// label 0. Same cloud → same bytes, whatever was written before. Throws Error naming the file
// (e.g. a label not in `labels`). Keeps its buffers from one cloud to the next (a compressed
// frame needs ~25 MB); `labels` must outlive it.
class CloudWriter {
 public:
  CloudWriter(const LabelSet& labels, PcdData data);
  void Write(const fs::path& path, const AnnotatedCloud& cloud);

 private:
  const LabelSet& labels_;
  PcdData data_;
  std::vector<uint32_t> colors_;   // packed rgb by label
  std::vector<uint32_t> columns_;  // binary_compressed: the field values, field by field
  std::vector<char> packed_;       // binary_compressed: the two sizes, then the LZF bytes
};

// One cloud with a CloudWriter of its own.
void WriteCloud(const fs::path& path, const AnnotatedCloud& cloud, const LabelSet& labels,
                PcdData data = PcdData::kBinaryCompressed);

// Reads a PCD written by WriteCloud, or any binary or binary_compressed PCD with those fields (in
// any order; extra fields and bytes after the last point, which PCL's writer adds, are ignored).
// Checks fields (names, types, sizes, counts), VIEWPOINT (required), sizes and truncation (and
// the LZF data), finite coordinates and confidences in 0..1. Throws Error(path, field, ...), e.g.
// "clouds/0.2.pcd: fields: missing 'confidence'".
AnnotatedCloud ReadCloud(const fs::path& path);
// The same into `cloud`, reusing its memory: for loops over many frames (fresh memory for 300k
// points costs more than reading them). On error `cloud` holds no meaningful points.
void ReadCloud(const fs::path& path, AnnotatedCloud& cloud);

// RUN/clouds/<timestamp>.pcd
fs::path CloudPath(const fs::path& run_dir, const std::string& timestamp);

}  // namespace semexp::cloud
