#pragma once

#include <algorithm>
#include <array>

#include "pipeline/segmentation/frame_segmentation.h"

namespace semexp::segmentation {

// One pixel's ranked classes, rank 1 first. cls = -1 means no class at that rank (stored as 0);
// probabilities are expected to be non-increasing and to sum to at most 1.
struct Ranked {
  std::array<int, kTopK> cls{-1, -1, -1};
  std::array<float, kTopK> prob{};
};

// A frame of the given size with every pixel "none" (label 0, confidence 0); top-k images are
// allocated when `with_topk`.
FrameSegmentation EmptyFrame(int width, int height, bool with_topk);

// Stores `r` at (x, y): labels/confidence take rank 1, the top-k images (when allocated) all
// ranks. The stored probabilities never increase with rank and never sum above 65535, whatever
// the rounding.
inline void SetPixel(FrameSegmentation& frame, int x, int y, const Ranked& r) {
  if (frame.topk_class.empty()) {  // rank 1 alone: the ranks below never change it
    const bool has = r.cls[0] >= 0;
    frame.labels.at(x, y) = has ? static_cast<uint8_t>(r.cls[0] + 1) : 0;
    frame.confidence.at(x, y) = has ? EncodeUnit(r.prob[0]) : 0;
    return;
  }
  std::array<uint8_t, kTopK> cls{};
  std::array<uint16_t, kTopK> prob{};
  int sum = 0;
  for (int k = 0; k < kTopK; ++k) {
    const auto rank = static_cast<size_t>(k);
    if (r.cls[rank] < 0) continue;
    cls[rank] = static_cast<uint8_t>(r.cls[rank] + 1);
    prob[rank] = EncodeUnit(r.prob[rank]);
    // Rounding must not reorder ranks or push the sum past 1 (Bayesian fusion relies on both).
    if (k > 0) prob[rank] = std::min(prob[rank], prob[rank - 1]);
    prob[rank] = static_cast<uint16_t>(std::min(static_cast<int>(prob[rank]), 65535 - sum));
    sum += prob[rank];
  }
  frame.labels.at(x, y) = cls[0];
  frame.confidence.at(x, y) = prob[0];
  for (int k = 0; k < kTopK; ++k) {
    frame.topk_class.at(x, y, k) = cls[static_cast<size_t>(k)];
    frame.topk_prob.at(x, y, k) = prob[static_cast<size_t>(k)];
  }
}

}  // namespace semexp::segmentation
