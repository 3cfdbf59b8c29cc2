#pragma once

#include "pipeline/core/camera.h"
#include "pipeline/core/image.h"

namespace semexp::render {
struct RenderedView;
}

namespace semexp::sensor {

// What the simulated sensor records of one rendered view, as a flight stores it: 16-bit depth
// and the ground-truth label (class id + 1) and instance images, with no label or instance
// where there is no depth (one measurement).
struct SensorFrame {
  ImageU8 rgb;
  ImageU16 depth;
  ImageU8 labels;
  ImageU16 instances;
};

SensorFrame EncodeView(const render::RenderedView& view, const PinholeCamera& camera);

}  // namespace semexp::sensor
