#include "pipeline/segmentation/topk.h"

#include <algorithm>

namespace semexp::segmentation {

FrameSegmentation EmptyFrame(int width, int height, bool with_topk) {
  FrameSegmentation f;
  f.labels = ImageU8(width, height, 1);
  f.confidence = ImageU16(width, height, 1);
  if (with_topk) {
    f.topk_class = ImageU8(width, height, kTopK);
    f.topk_prob = ImageU16(width, height, kTopK);
  }
  return f;
}

void SetPixel(FrameSegmentation& frame, int x, int y, const Ranked& r) {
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
  if (frame.topk_class.empty()) return;
  for (int k = 0; k < kTopK; ++k) {
    frame.topk_class.at(x, y, k) = cls[static_cast<size_t>(k)];
    frame.topk_prob.at(x, y, k) = prob[static_cast<size_t>(k)];
  }
}

}  // namespace semexp::segmentation
