#pragma once

#include <cstdint>
#include <string>

#include "pipeline/segmentation/noise_model.h"
#include "pipeline/segmentation/onnx_backend.h"

namespace semexp::app {
struct StageContext;
}

namespace semexp::stages {

// Options of semexp-segment (schemas/segmentation.md).
struct SegmentOptions {
  std::string backend = "synthetic";  // synthetic | onnx | precomputed | none
  uint64_t seed = 1;                  // synthetic: mixed with each frame's timestamp
  std::string noise_model = segmentation::DefaultNoiseModelPath();  // synthetic: the noise model YAML
  std::string
      input;         // precomputed: directory of <ts>.label.png ...; empty = RUN/segmentation_input
  segmentation::OnnxOptions onnx;  // onnx: model and pre-processing

  // Throws UsageError naming the option.
  void Check() const;
};

// Segments every frame of RUN/flight into RUN/segmentation (published atomically, so a failure
// leaves the previous output or none) and records inputs and outputs with their hashes.
void RunSegment(const SegmentOptions& options, app::StageContext& ctx);

}  // namespace semexp::stages
