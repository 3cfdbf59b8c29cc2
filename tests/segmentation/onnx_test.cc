// The onnx backend on tiny generated models (tests/fixtures/onnx/make_tiny_model.py) whose
// output is computed here by hand: pre-processing (mean, scale, channel order, resize), softmax,
// top-k, and refusal of files that are not models or give the wrong number of classes.
#include "pipeline/segmentation/onnx_backend.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "pipeline/core/error.h"
#include "tests/support/temp_dir.h"

namespace semexp::segmentation {
namespace {

using semexp::testing::TempDir;

// Writes a model with make_tiny_model.py (Debian's python3-onnx; /usr/bin/python3 on purpose,
// a pyenv python earlier on PATH would lack it).
std::string MakeModel(const TempDir& dir, const std::string& name, const std::string& args) {
  const std::string out = (dir / name).string();
  const std::string cmd = "/usr/bin/python3 " + std::string(SEMEXP_SOURCE_DIR) +
                          "/tests/fixtures/onnx/make_tiny_model.py --out " + out + " " + args;
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd << " (is python3-onnx installed? make deps)";
  return out;
}

// 160 x 120: left half red (200, 0, 0), right half green (0, 200, 0).
ImageU8 HalfRedHalfGreen() {
  ImageU8 rgb(160, 120, 3);
  for (int y = 0; y < 120; ++y) {
    for (int x = 0; x < 160; ++x) rgb.at(x, y, x < 80 ? 0 : 1) = 200;
  }
  return rgb;
}

// The tiny model by hand: scores wall = 0.1·in0, floor = 0.1·in1, chair = 0.1·in2, 147 others 0,
// in = (pixel - mean) × scale in the model's channel order; p = softmax.
struct Expected {
  int cls;
  double p1;
  double p_other;  // each class with score 0
};
Expected ByHand(double in0, double in1, double in2) {
  const double s[3] = {0.1 * in0, 0.1 * in1, 0.1 * in2};
  const int ids[3] = {0, 3, 19};
  const double sum = std::exp(s[0]) + std::exp(s[1]) + std::exp(s[2]) + 147;
  int best = 0;
  for (int k = 1; k < 3; ++k) best = s[k] > s[best] ? k : best;
  return {ids[best], std::exp(s[best]) / sum, 1 / sum};
}

constexpr double kB = 104.007, kG = 116.669, kR = 122.679;  // the Caffe PSPNet BGR mean
constexpr double kUnit = 1.0 / 65535;

class SegmentOnnx : public ::testing::Test {
 protected:
  TempDir dir;
  std::string model150 = MakeModel(dir, "tiny150.onnx", "--classes 150");
};

TEST_F(SegmentOnnx, BgrMeanAndSoftmaxByHand) {
  OnnxOptions o;
  o.model = model150;
  o.input_size = 0;  // the image's own size: every pixel is computed exactly
  OnnxSegmenter seg(o, "ade20k150", 150);
  const FrameSegmentation f = seg.Segment(HalfRedHalfGreen());
  // Red in BGR order: in = (0 - 104.007, 0 - 116.669, 200 - 122.679): chair, 0.9394.
  const Expected red = ByHand(-kB, -kG, 200 - kR);
  ASSERT_EQ(red.cls, 19);
  EXPECT_NEAR(red.p1, 0.9394, 1e-4);
  EXPECT_EQ(f.labels.at(10, 60), 20);
  EXPECT_NEAR(f.confidence.at(10, 60) * kUnit, red.p1, 2e-5);
  // Ranks 2-3: ties at score 0 go to the lowest ids, building (1) and sky (2).
  EXPECT_EQ(f.topk_class.at(10, 60, 1), 2);
  EXPECT_EQ(f.topk_class.at(10, 60, 2), 3);
  EXPECT_NEAR(f.topk_prob.at(10, 60, 1) * kUnit, red.p_other, 2e-5);
  // Green: in = (-104.007, 200 - 116.669, -122.679): floor, 0.9711.
  const Expected green = ByHand(-kB, 200 - kG, -kR);
  ASSERT_EQ(green.cls, 3);
  EXPECT_EQ(f.labels.at(150, 60), 4);
  EXPECT_NEAR(f.confidence.at(150, 60) * kUnit, green.p1, 2e-5);
}

TEST_F(SegmentOnnx, RgbOrderAndScale) {
  OnnxOptions o;
  o.model = model150;
  o.input_size = 0;
  o.channel_order = ChannelOrder::kRgb;
  o.scale = 0.5;
  OnnxSegmenter seg(o, "ade20k150", 150);
  const FrameSegmentation f = seg.Segment(HalfRedHalfGreen());
  // Red in RGB order: in = ((200 - 104.007) · 0.5, ...): wall.
  const Expected red = ByHand((200 - kB) * 0.5, -kG * 0.5, -kR * 0.5);
  ASSERT_EQ(red.cls, 0);
  EXPECT_EQ(f.labels.at(10, 60), 1);
  EXPECT_NEAR(f.confidence.at(10, 60) * kUnit, red.p1, 2e-5);
}

TEST_F(SegmentOnnx, ResizedInputMapsBackToEveryPixel) {
  OnnxOptions o;
  o.model = model150;
  o.input_size = 64;  // 160 x 120 → 64 x 64 and back by nearest output pixel
  OnnxSegmenter seg(o, "ade20k150", 150);
  const FrameSegmentation f = seg.Segment(HalfRedHalfGreen());
  ASSERT_EQ(f.labels.width, 160);
  ASSERT_EQ(f.labels.height, 120);
  const Expected red = ByHand(-kB, -kG, 200 - kR);
  for (const auto& [x, y] : {std::pair{0, 0}, std::pair{40, 60}, std::pair{70, 119}}) {
    EXPECT_EQ(f.labels.at(x, y), 20);
    EXPECT_NEAR(f.confidence.at(x, y) * kUnit, red.p1, 2e-5);
  }
  for (const auto& [x, y] : {std::pair{90, 0}, std::pair{159, 119}})
    EXPECT_EQ(f.labels.at(x, y), 4);
}

TEST_F(SegmentOnnx, ProbabilityOutputMatchesLogitsWithSoftmax) {
  OnnxOptions o;
  o.model = model150;
  o.input_size = 0;
  const FrameSegmentation logits = OnnxSegmenter(o, "ade20k150", 150).Segment(HalfRedHalfGreen());
  o.model = MakeModel(dir, "soft150.onnx", "--classes 150 --softmax");
  o.output = ScoreKind::kProbabilities;
  const FrameSegmentation probs = OnnxSegmenter(o, "ade20k150", 150).Segment(HalfRedHalfGreen());
  EXPECT_EQ(probs.labels.data, logits.labels.data);
  EXPECT_EQ(probs.topk_class.data, logits.topk_class.data);
  for (size_t i = 0; i < probs.topk_prob.data.size(); ++i) {
    ASSERT_NEAR(probs.topk_prob.data[i], logits.topk_prob.data[i], 2) << i;
  }
}

TEST_F(SegmentOnnx, LogitsGivenAsProbabilitiesAreRefused) {
  OnnxOptions o;
  o.model = model150;
  o.output = ScoreKind::kProbabilities;
  OnnxSegmenter seg(o, "ade20k150", 150);
  try {
    seg.Segment(HalfRedHalfGreen());
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.file(), model150);
    EXPECT_NE(e.message().find("not a probability (use --output logits)"), std::string::npos);
  }
}

TEST_F(SegmentOnnx, WrongClassCountIsRefused) {
  OnnxOptions o;
  o.model = MakeModel(dir, "tiny7.onnx", "--classes 7");
  OnnxSegmenter seg(o, "ade20k150", 150);
  try {
    seg.Segment(HalfRedHalfGreen());
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.file(), o.model);
    EXPECT_EQ(e.message(), "model gives 7 classes, label set ade20k150 has 150");
    EXPECT_EQ(e.code(), ExitCode::kFailed);
  }
}

TEST_F(SegmentOnnx, NumClassesMustMatchTheLabelSet) {
  OnnxOptions o;
  o.model = model150;
  o.num_classes = 7;
  try {
    OnnxSegmenter seg(o, "ade20k150", 150);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.field(), "--num-classes");
    EXPECT_EQ(e.code(), ExitCode::kUsage);
  }
}

TEST_F(SegmentOnnx, FilesThatAreNotModelsAreRefused) {
  semexp::testing::WriteText(dir / "text.onnx", "this is not a model\n");
  const std::string bytes = semexp::testing::ReadText(model150);
  semexp::testing::WriteText(dir / "truncated.onnx", bytes.substr(0, bytes.size() / 2));
  semexp::testing::WriteText(dir / "empty.onnx", "");
  for (const char* name : {"text.onnx", "truncated.onnx", "empty.onnx", "missing.onnx"}) {
    OnnxOptions o;
    o.model = (dir / name).string();
    try {
      OnnxSegmenter seg(o, "ade20k150", 150);
      FAIL() << name;
    } catch (const Error& e) {
      EXPECT_EQ(e.file(), o.model);
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
  }
}

TEST(SegmentOnnxOptions, CheckNamesTheOption) {
  auto field_of = [](const OnnxOptions& o) {
    try {
      o.Check();
    } catch (const UsageError& e) {
      return e.field();
    }
    return std::string();
  };
  OnnxOptions o;
  EXPECT_EQ(field_of(o), "");
  o.mean = {1, 2};
  EXPECT_EQ(field_of(o), "--mean");
  o = OnnxOptions();
  o.scale = 0;
  EXPECT_EQ(field_of(o), "--scale");
  o = OnnxOptions();
  o.input_size = 3;
  EXPECT_EQ(field_of(o), "--input-size");
}

}  // namespace
}  // namespace semexp::segmentation
