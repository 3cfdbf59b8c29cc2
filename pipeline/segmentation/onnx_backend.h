#pragma once

#include <memory>
#include <string>
#include <vector>

#include "pipeline/core/image.h"
#include "pipeline/segmentation/frame_segmentation.h"

namespace semexp::segmentation {

// The channel order the model expects its input in.
enum class ChannelOrder { kBgr, kRgb };
// What the model's output channels are: logits (a softmax is applied) or probabilities.
enum class ScoreKind { kLogits, kProbabilities };

// Options of the onnx backend: PSPNet-style pre-processing (the authors' semantic_cloud ran
// PSPNet-ResNet50 on ADE20K at 473 × 473 with the Caffe BGR mean and a softmax).
struct OnnxOptions {
  std::string model;     // --model: the ONNX file (input 1×3×H×W, output 1×C×H'×W')
  int input_size = 473;  // --input-size: square network input; 0 = the image's own size
  std::vector<double> mean = {104.007, 116.669, 122.679};  // --mean, in the model's channel order
  double scale = 1.0;                 // --scale: input = (pixel - mean) × scale
  ChannelOrder channel_order = ChannelOrder::kBgr;  // --channel-order: what the model expects
  int num_classes = 0;  // --num-classes: classes the model must give; 0 = the label set's
  ScoreKind output = ScoreKind::kLogits;  // --output: logits (softmax applied) | probabilities

  // Throws UsageError naming the option.
  void Check() const;
};

// Runs an ONNX semantic-segmentation model with OpenCV DNN. Scores come back at the network's
// output size; each image pixel takes the top-k of the nearest output pixel.
class OnnxSegmenter {
 public:
  // Loads the model; throws Error naming the file when it is not a readable ONNX model, and
  // UsageError when --num-classes disagrees with the label set.
  OnnxSegmenter(const OnnxOptions& options, std::string label_set, int label_set_size);
  ~OnnxSegmenter();
  OnnxSegmenter(const OnnxSegmenter&) = delete;
  OnnxSegmenter& operator=(const OnnxSegmenter&) = delete;

  // Segments one RGB image (3 channels, R first). Throws Error naming the model when its output
  // is not 1×C×H×W with C = the label set's size, or not finite / not probabilities.
  FrameSegmentation Segment(const ImageU8& rgb);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace semexp::segmentation
