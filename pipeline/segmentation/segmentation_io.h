#pragma once

#include <filesystem>
#include <string>

#include "pipeline/core/image.h"

namespace semexp::segmentation {

namespace fs = std::filesystem;

// Number of ranked classes kept per pixel for Bayesian fusion.
inline constexpr int kTopK = 3;

// What RUN/segmentation/segmentation.yaml says about the per-frame files (schemas/segmentation.md).
struct SegmentationInfo {
  std::string backend;  // synthetic | onnx | precomputed | none
  std::string label_set = "ade20k150";
  bool has_images = true;  // false for backend none: no per-frame files at all
  bool has_topk = false;   // <ts>.topk_class.png / <ts>.topk_prob.png present
  size_t frames = 0;       // frames segmented (= frames of the flight)
};

// One frame's segmentation. Label images use class id + 1 (0 = none); confidences and
// probabilities are stored as value × 65535. Top-k images have kTopK channels, rank 1 first
// (rank 1 equals labels/confidence).
struct FrameSegmentation {
  ImageU8 labels;       // 1 channel
  ImageU16 confidence;  // 1 channel
  ImageU8 topk_class;   // kTopK channels, empty when the backend gives no top-k
  ImageU16 topk_prob;   // kTopK channels, likewise
};

fs::path LabelPath(const fs::path& seg_dir, const std::string& timestamp);
fs::path ConfidencePath(const fs::path& seg_dir, const std::string& timestamp);
fs::path TopkClassPath(const fs::path& seg_dir, const std::string& timestamp);
fs::path TopkProbPath(const fs::path& seg_dir, const std::string& timestamp);

void WriteInfo(const fs::path& seg_dir, const SegmentationInfo& info);
// Throws Error naming segmentation.yaml and the field.
SegmentationInfo ReadInfo(const fs::path& seg_dir);

// Writes the frame's images (top-k only when present).
void WriteFrame(const fs::path& seg_dir, const std::string& timestamp, const FrameSegmentation& f);
// Reads and checks one frame: sizes must be width × height, bit depths and channels as above.
FrameSegmentation ReadFrame(const fs::path& seg_dir, const SegmentationInfo& info,
                            const std::string& timestamp, int width, int height);

// value × 65535, rounded and clamped: the stored form of a confidence or probability.
uint16_t EncodeUnit(float value);
inline float DecodeUnit(uint16_t stored) { return static_cast<float>(stored) / 65535.0F; }

}  // namespace semexp::segmentation
