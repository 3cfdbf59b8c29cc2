#include "pipeline/segmentation/onnx_backend.h"

#include <array>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>

#include "pipeline/core/error.h"
#include "pipeline/core/fs.h"
#include "pipeline/segmentation/topk.h"

namespace semexp::segmentation {
namespace {

// Keeps the k best scores of one pixel, best first; on ties the lower class id stays ahead.
struct TopScores {
  std::array<int, kTopK> cls{-1, -1, -1};
  std::array<float, kTopK> score{-std::numeric_limits<float>::infinity(),
                                 -std::numeric_limits<float>::infinity(),
                                 -std::numeric_limits<float>::infinity()};

  void Offer(int c, float s) {
    size_t k = kTopK;
    while (k > 0 && s > score[k - 1]) --k;
    if (k == kTopK) return;
    for (size_t j = kTopK - 1; j > k; --j) {
      cls[j] = cls[j - 1];
      score[j] = score[j - 1];
    }
    cls[k] = c;
    score[k] = s;
  }
};

std::string ShapeText(const cv::Mat& m) {
  std::string text;
  for (int d = 0; d < m.dims; ++d) {
    if (d > 0) text += 'x';
    text += std::to_string(m.size[d]);
  }
  return text.empty() ? "empty" : text;
}

// Each output pixel's best kTopK classes and their probabilities (softmax over the classes when
// the scores are logits) from the model's C planes of `plane` scores; a non-finite score, or a
// score outside 0..1 when they should be probabilities, is an error naming the model.
std::vector<Ranked> RankScores(const float* s, int classes, size_t plane, bool logits,
                               const std::string& file) {
  std::vector<TopScores> top(plane);
  for (int c = 0; c < classes; ++c) {
    const float* channel = s + static_cast<size_t>(c) * plane;
    for (size_t p = 0; p < plane; ++p) {
      const float v = channel[p];
      // Plain ifs: this loop runs classes × pixels times, messages are built only on failure.
      if (!std::isfinite(v)) {
        throw Error(file, "output", "non-finite score for class " + std::to_string(c));
      }
      if (!logits && !(v >= 0 && v <= 1.0001F)) {
        throw Error(file, "output",
                    "score " + std::to_string(v) + " is not a probability (use --output logits)");
      }
      top[p].Offer(c, v);
    }
  }
  std::vector<double> exp_sum(plane, 0.0);
  if (logits) {  // softmax over classes, shifted by the best score for range safety
    for (int c = 0; c < classes; ++c) {
      const float* channel = s + static_cast<size_t>(c) * plane;
      for (size_t p = 0; p < plane; ++p) {
        exp_sum[p] += std::exp(static_cast<double>(channel[p]) - top[p].score[0]);
      }
    }
  }
  std::vector<Ranked> ranked(plane);
  for (size_t p = 0; p < plane; ++p) {
    for (size_t k = 0; k < kTopK; ++k) {
      ranked[p].cls[k] = top[p].cls[k];
      const double v = top[p].score[k];
      ranked[p].prob[k] = static_cast<float>(logits ? std::exp(v - top[p].score[0]) / exp_sum[p]
                                                    : std::min(1.0, v));
    }
  }
  return ranked;
}

// A width × height frame, each pixel taking the ranks of the nearest of out_w × out_h output
// pixels (the one whose footprint holds the pixel's centre).
FrameSegmentation Upsample(const std::vector<Ranked>& ranked, int out_w, int out_h, int width,
                           int height) {
  FrameSegmentation out = EmptyFrame(width, height, true);
  for (int y = 0; y < height; ++y) {
    const int sy = std::min(out_h - 1, (2 * y + 1) * out_h / (2 * height));
    for (int x = 0; x < width; ++x) {
      const int sx = std::min(out_w - 1, (2 * x + 1) * out_w / (2 * width));
      SetPixel(out, x, y, ranked[static_cast<size_t>(sy) * out_w + sx]);
    }
  }
  return out;
}

}  // namespace

void OnnxOptions::Check() const {
  if (input_size != 0 && (input_size < 8 || input_size > 4096)) {
    throw UsageError("--input-size", "expected 0 (the image's size) or 8..4096");
  }
  if (mean.size() != 3) throw UsageError("--mean", "expected 3 values (the model's channel order)");
  for (const double m : mean) {
    if (!std::isfinite(m)) throw UsageError("--mean", "expected finite values");
  }
  if (!std::isfinite(scale) || scale <= 0) throw UsageError("--scale", "expected a number > 0");
  if (num_classes < 0 || num_classes > 255) {
    throw UsageError("--num-classes", "expected 0 (the label set's size) or 1..255");
  }
}

struct OnnxSegmenter::Impl {
  OnnxOptions options;
  std::string label_set;
  int classes = 0;
  cv::dnn::Net net;
};

OnnxSegmenter::OnnxSegmenter(const OnnxOptions& options, std::string label_set, int label_set_size)
    : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  impl_->label_set = std::move(label_set);
  impl_->classes = label_set_size;
  if (options.num_classes != 0 && options.num_classes != label_set_size) {
    throw UsageError("--num-classes", "is " + std::to_string(options.num_classes) +
                                          " but label set " + impl_->label_set + " has " +
                                          std::to_string(label_set_size) + " classes");
  }
  const std::string& file = options.model;
  Require(fs::exists(file), file, "", "file not found");
  // OpenCV would log its own multi-line errors; we report each failure as one line.
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  try {
    impl_->net = cv::dnn::readNetFromONNX(file);
  } catch (const cv::Exception& e) {
    throw Error(file, "", "not a readable ONNX model (" + e.err + ")");
  }
  Require(!impl_->net.empty(), file, "", "not a readable ONNX model (no layers)");
  impl_->net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  impl_->net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
}

OnnxSegmenter::~OnnxSegmenter() = default;

FrameSegmentation OnnxSegmenter::Segment(const ImageU8& rgb) {
  const OnnxOptions& o = impl_->options;
  const std::string& file = o.model;
  cv::Mat image(rgb.height, rgb.width, CV_8UC3, const_cast<uint8_t*>(rgb.data.data()));
  cv::Mat input;
  if (o.channel_order == ChannelOrder::kBgr) {
    cv::cvtColor(image, input, cv::COLOR_RGB2BGR);
  } else {
    input = image;
  }
  const cv::Size size = o.input_size > 0 ? cv::Size(o.input_size, o.input_size) : image.size();
  // (pixel - mean) × scale, resized bilinearly, as blobFromImage does it.
  const cv::Mat blob =
      cv::dnn::blobFromImage(input, o.scale, size, cv::Scalar(o.mean[0], o.mean[1], o.mean[2]),
                             /*swapRB=*/false, /*crop=*/false, CV_32F);
  cv::Mat scores;
  try {
    impl_->net.setInput(blob);
    scores = impl_->net.forward();
  } catch (const cv::Exception& e) {
    throw Error(file, "forward",
                "the model failed on a 1x3x" + std::to_string(size.height) + "x" +
                    std::to_string(size.width) + " input (" + e.err + ")");
  }
  Require(scores.dims == 4 && scores.size[0] == 1 && scores.type() == CV_32F, file, "output",
          "expected 1xCxHxW float scores, got " + ShapeText(scores));
  const int classes = scores.size[1];
  Require(classes == impl_->classes, file, "output",
          "model gives " + std::to_string(classes) + " classes, label set " + impl_->label_set +
              " has " + std::to_string(impl_->classes));
  const int out_h = scores.size[2];
  const int out_w = scores.size[3];
  const size_t plane = static_cast<size_t>(out_h) * out_w;
  const float* s = scores.ptr<float>();
  const bool logits = o.output == ScoreKind::kLogits;
  return Upsample(RankScores(s, classes, plane, logits, file), out_w, out_h, rgb.width, rgb.height);
}

}  // namespace semexp::segmentation
