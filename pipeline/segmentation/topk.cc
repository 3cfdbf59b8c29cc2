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

}  // namespace semexp::segmentation
