#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "pipeline/segmentation/noise_model.h"
#include "pipeline/segmentation/onnx_backend.h"

namespace semexp::app {
struct StageContext;
}

namespace semexp::stages {

// Where the labels come from: the synthetic noise model over ground-truth labels, an ONNX model,
// precomputed images, or nowhere (geometry only).
enum class SegmentBackend { kSynthetic, kOnnx, kPrecomputed, kNone };

// The command line's names of --backend, --channel-order and --output.
inline const std::vector<std::pair<std::string, SegmentBackend>> kSegmentBackendNames = {
    {"synthetic", SegmentBackend::kSynthetic},
    {"onnx", SegmentBackend::kOnnx},
    {"precomputed", SegmentBackend::kPrecomputed},
    {"none", SegmentBackend::kNone}};
inline const std::vector<std::pair<std::string, segmentation::ChannelOrder>> kChannelOrderNames = {
    {"bgr", segmentation::ChannelOrder::kBgr}, {"rgb", segmentation::ChannelOrder::kRgb}};
inline const std::vector<std::pair<std::string, segmentation::ScoreKind>> kScoreKindNames = {
    {"logits", segmentation::ScoreKind::kLogits},
    {"probabilities", segmentation::ScoreKind::kProbabilities}};

// Options of semexp-segment (schemas/segmentation.md).
struct SegmentOptions {
  SegmentBackend backend = SegmentBackend::kSynthetic;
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
