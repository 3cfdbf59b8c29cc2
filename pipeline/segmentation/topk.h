#pragma once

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

// Stores `r` at (x, y): labels/confidence take rank 1, the top-k images all ranks. The stored
// probabilities never increase with rank and never sum above 65535, whatever the rounding.
void SetPixel(FrameSegmentation& frame, int x, int y, const Ranked& r);

}  // namespace semexp::segmentation
