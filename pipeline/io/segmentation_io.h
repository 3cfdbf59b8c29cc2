#pragma once

#include <filesystem>
#include <string>

#include "pipeline/core/image.h"
#include "pipeline/segmentation/frame_segmentation.h"

namespace semexp::io {

namespace fs = std::filesystem;

// What RUN/segmentation/segmentation.yaml says about the per-frame files (schemas/segmentation.md).
struct SegmentationInfo {
  std::string backend;  // synthetic | onnx | precomputed | none
  std::string label_set = "ade20k150";
  bool has_images = true;  // false for backend none: no per-frame files at all
  bool has_topk = false;   // <ts>.topk_class.png / <ts>.topk_prob.png present
  size_t frames = 0;       // frames segmented (= frames of the flight)
};

fs::path LabelPath(const fs::path& seg_dir, const std::string& timestamp);
fs::path ConfidencePath(const fs::path& seg_dir, const std::string& timestamp);
fs::path TopkClassPath(const fs::path& seg_dir, const std::string& timestamp);
fs::path TopkProbPath(const fs::path& seg_dir, const std::string& timestamp);

void WriteInfo(const fs::path& seg_dir, const SegmentationInfo& info);
// Throws Error naming segmentation.yaml and the field.
SegmentationInfo ReadInfo(const fs::path& seg_dir);

// Writes the frame's images (top-k only when present).
void WriteFrame(const fs::path& seg_dir, const std::string& timestamp, const segmentation::FrameSegmentation& f);
// Reads and checks one frame: sizes must be width × height, bit depths and channels as above.
segmentation::FrameSegmentation ReadFrame(const fs::path& seg_dir, const SegmentationInfo& info,
                            const std::string& timestamp, int width, int height);

}  // namespace semexp::io
