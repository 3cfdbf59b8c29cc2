#include "pipeline/io/precomputed_segmentation.h"

#include <array>

#include "pipeline/core/error.h"

namespace semexp::io {

using segmentation::FrameSegmentation;
using segmentation::kTopK;

namespace {

std::string Pixel(int x, int y) {
  return "pixel (" + std::to_string(x) + ", " + std::to_string(y) + ")";
}

// Stored probabilities are rounded per rank, so their sum may exceed 65535 by one unit per rank.
constexpr int kSumTolerance = kTopK;

// Per pixel: the condition first, the message (strings) only for a pixel that fails.
void CheckTopk(const FrameSegmentation& f, const fs::path& dir, const std::string& ts,
               const LabelSet& labels) {
  const std::string class_file = TopkClassPath(dir, ts).string();
  const std::string prob_file = TopkProbPath(dir, ts).string();
  for (int y = 0; y < f.labels.height; ++y) {
    for (int x = 0; x < f.labels.width; ++x) {
      if (f.topk_class.at(x, y, 0) != f.labels.at(x, y)) {
        throw Error(
            class_file, Pixel(x, y),
            "rank 1 must equal the label image (" + std::to_string(f.labels.at(x, y)) + ")");
      }
      if (f.labels.at(x, y) != 0 && f.topk_prob.at(x, y, 0) != f.confidence.at(x, y)) {
        throw Error(prob_file, Pixel(x, y), "rank 1 must equal the confidence image");
      }
      int sum = 0;
      for (int k = 0; k < kTopK; ++k) {
        const int cls = f.topk_class.at(x, y, k);
        if (cls != 0 && !labels.Contains(cls - 1)) {
          throw Error(
              class_file, Pixel(x, y),
              "class id + 1 = " + std::to_string(cls) + " is not in label set " + labels.name());
        }
        const int prob = f.topk_prob.at(x, y, k);
        if (k > 0 && prob > f.topk_prob.at(x, y, k - 1)) {
          throw Error(prob_file, Pixel(x, y), "probabilities must not increase with rank");
        }
        sum += prob;
      }
      if (sum > 65535 + kSumTolerance) {
        throw Error(prob_file, Pixel(x, y),
                    "probabilities sum to " + std::to_string(sum / 65535.0) + " (> 1)");
      }
    }
  }
}

}  // namespace

void CheckLabelIds(const ImageU8& labels_plus_one, const fs::path& file, const LabelSet& labels) {
  // One look-up per value, not per pixel; the message is built only for a pixel that fails.
  std::array<bool, 256> valid{};
  valid[0] = true;
  for (int v = 1; v < 256; ++v) valid[static_cast<size_t>(v)] = labels.Contains(v - 1);
  for (int y = 0; y < labels_plus_one.height; ++y) {
    for (int x = 0; x < labels_plus_one.width; ++x) {
      const int v = labels_plus_one.at(x, y);
      if (!valid[static_cast<size_t>(v)]) {
        throw Error(file.string(), Pixel(x, y),
                    "class id + 1 = " + std::to_string(v) + " is not in label set " +
                        labels.name() + " (1.." + std::to_string(labels.size()) + ", 0 = none)");
      }
    }
  }
}

bool PrecomputedHasTopk(const fs::path& input_dir, const std::string& first_timestamp) {
  return fs::exists(TopkClassPath(input_dir, first_timestamp));
}

FrameSegmentation ReadPrecomputed(const fs::path& input_dir, const std::string& timestamp,
                                  int width, int height, const LabelSet& labels, bool with_topk) {
  SegmentationInfo info;
  info.has_topk = with_topk;
  FrameSegmentation f = ReadFrame(input_dir, info, timestamp, width, height);
  CheckLabelIds(f.labels, LabelPath(input_dir, timestamp), labels);
  if (with_topk) CheckTopk(f, input_dir, timestamp, labels);
  for (size_t p = 0; p < f.labels.data.size(); ++p) {
    if (f.labels.data[p] != 0) continue;
    f.confidence.data[p] = 0;
    if (!with_topk) continue;
    for (size_t k = 0; k < kTopK; ++k) f.topk_prob.data[p * kTopK + k] = 0;
    for (size_t k = 0; k < kTopK; ++k) f.topk_class.data[p * kTopK + k] = 0;
  }
  return f;
}

}  // namespace semexp::io
