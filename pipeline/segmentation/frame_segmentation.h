#pragma once

#include <cmath>
#include <cstdint>

#include "pipeline/core/image.h"

namespace semexp::segmentation {

// Number of ranked classes kept per pixel for Bayesian fusion.
inline constexpr int kTopK = 3;

// One frame's segmentation. Label images use class id + 1 (0 = none); confidences and
// probabilities are stored as value × 65535. Top-k images have kTopK channels, rank 1 first
// (rank 1 equals labels/confidence).
struct FrameSegmentation {
  ImageU8 labels;       // 1 channel
  ImageU16 confidence;  // 1 channel
  ImageU8 topk_class;   // kTopK channels, empty when the backend gives no top-k
  ImageU16 topk_prob;   // kTopK channels, likewise
};

// value × 65535, rounded half away from zero and clamped: the stored form of a confidence or
// probability. Inline, once per pixel and rank: the product of a float and 65535 is exact in
// double and its fraction x - trunc(x) is exact too, so this is std::lround without the call.
inline uint16_t EncodeUnit(float value) {
  if (!std::isfinite(value) || value <= 0) return 0;
  if (value >= 1) return 65535;
  const double scaled = static_cast<double>(value) * 65535.0;
  const auto whole = static_cast<uint32_t>(scaled);
  return static_cast<uint16_t>(whole + (scaled - whole >= 0.5 ? 1U : 0U));
}
inline float DecodeUnit(uint16_t stored) { return static_cast<float>(stored) / 65535.0F; }

}  // namespace semexp::segmentation
