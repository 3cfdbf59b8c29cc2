#pragma once

#include <cstdint>
#include <string_view>

#include "pipeline/core/camera.h"
#include "pipeline/core/image.h"
#include "pipeline/segmentation/noise_model.h"
#include "pipeline/segmentation/frame_segmentation.h"

namespace semexp::segmentation {

// The generator seed of one frame: --seed mixed with a stable hash (FNV-1a) of the frame's
// timestamp string, so a frame gives the same output whatever else the flight holds.
uint64_t FrameSeed(uint64_t seed, std::string_view timestamp);

// The synthetic stand-in for PSPNet (schemas/segmentation.md): from a frame's ground-truth labels
// (class id + 1, 0 = none) and raw depth, confidences falling with range, grazing angle and
// nearness to a label boundary plus low-frequency noise, region-coherent confusions with
// partner classes at low confidence, and top-k probabilities. Pixels without depth or label get
// label 0 and confidence 0. Every class id in `labels_gt` must be < model.partners.size().
// Without `with_topk` the top-k images stay empty; labels and confidence are the same either way
// (only Bayesian fusion reads ranks 2 and 3).
FrameSegmentation SegmentSynthetic(const NoiseModel& model, const PinholeCamera& camera,
                                   const ImageU8& labels_gt, const ImageU16& depth,
                                   uint64_t frame_seed, bool with_topk = true);

}  // namespace semexp::segmentation
