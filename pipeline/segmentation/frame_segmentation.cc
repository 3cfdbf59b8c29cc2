#include "pipeline/segmentation/frame_segmentation.h"

#include <cmath>

namespace semexp::segmentation {

uint16_t EncodeUnit(float value) {
  if (!std::isfinite(value) || value <= 0) return 0;
  if (value >= 1) return 65535;
  return static_cast<uint16_t>(std::lround(static_cast<double>(value) * 65535.0));
}

}  // namespace semexp::segmentation
