#pragma once

#include <filesystem>
#include <string>

#include "pipeline/core/labels.h"
#include "pipeline/io/segmentation_io.h"

namespace semexp::io {

namespace fs = std::filesystem;

// Whether a precomputed input directory carries top-k images: decided by the first frame's
// <ts>.topk_class.png; then every frame must have both top-k images.
bool PrecomputedHasTopk(const fs::path& input_dir, const std::string& first_timestamp);

// Reads one frame made by another tool, in our own file names and encodings
// (schemas/segmentation.md), and checks it: size, bit depth and channels, class ids in the label
// set, top-k rank 1 equal to label/confidence, probabilities non-increasing with rank and summing
// to ≤ 1. Pixels labelled 0 are normalised to confidence 0. Throws Error naming the file.
segmentation::FrameSegmentation ReadPrecomputed(const fs::path& input_dir, const std::string& timestamp,
                                  int width, int height, const LabelSet& labels, bool with_topk);

// Throws Error(file, "pixel (x, y)", ...) for a label image value above the label set's size.
void CheckLabelIds(const ImageU8& labels_plus_one, const fs::path& file, const LabelSet& labels);

}  // namespace semexp::io
