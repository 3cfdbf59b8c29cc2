// The synthetic backend's noise model on analytic planes: hand-checked confidences, confusions
// only to partners, top-k invariants and determinism.
#include "pipeline/segmentation/synthetic.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "tests/segmentation/test_util.h"

namespace semexp::segmentation {
namespace {

using testing::Ade20k;
using testing::Conf;
using testing::DefaultModel;
using testing::PlaneDepth;
using testing::SmallCamera;
using testing::Uniform;

constexpr uint8_t kWall = 1;    // class id 0 + 1
constexpr uint8_t kChair = 20;  // class id 19 + 1

NoiseModel Noiseless() {
  NoiseModel m = DefaultModel();
  m.noise_amplitude = 0;
  return m;
}

FrameSegmentation Segment(const NoiseModel& m, const ImageU8& labels, const ImageU16& depth,
                          uint64_t seed = 1, const std::string& ts = "0.000000") {
  return SegmentSynthetic(m, SmallCamera(), labels, depth, FrameSeed(seed, ts));
}

// Mean confidence of pixels at least `margin` pixels inside the image.
double InteriorMean(const FrameSegmentation& f, int margin) {
  double sum = 0;
  int n = 0;
  for (int y = margin; y < f.labels.height - margin; ++y) {
    for (int x = margin; x < f.labels.width - margin; ++x) {
      sum += Conf(f, x, y);
      ++n;
    }
  }
  return sum / n;
}

TEST(SegmentSynthetic, HeadOnWallAtOneMetreHandChecked) {
  const PinholeCamera cam = SmallCamera();
  const auto f = Segment(Noiseless(), Uniform(cam, kWall), PlaneDepth(cam, 0, 1, 1.0));
  // Centre: range 1 m ≤ full_range, head-on, no boundary: c = peak = 0.97.
  EXPECT_EQ(f.confidence.at(80, 60), 63569);  // round(0.97 × 65535)
  EXPECT_EQ(f.labels.at(80, 60), kWall);
  // Corner (0, 0): ray (-80, -60, fx)/fx, range 1.2332 m < 1.5, cos θ = 1 / 1.2332.
  const double ray_x = -80 / cam.fx;
  const double ray_y = -60 / cam.fx;
  const double range = std::sqrt(ray_x * ray_x + ray_y * ray_y + 1);
  EXPECT_NEAR(range, 1.2332, 1e-4);
  EXPECT_NEAR(Conf(f, 0, 0), 0.97 * std::pow(1 / range, 0.4), 2e-3);  // 0.892
}

TEST(SegmentSynthetic, HeadOnWallAtFourAndAHalfMetresHandChecked) {
  const PinholeCamera cam = SmallCamera();
  const auto f = Segment(Noiseless(), Uniform(cam, kWall), PlaneDepth(cam, 0, 1, 4.5));
  // 0.97 · exp(-0.18 · (4.5 - 1.5)) = 0.56527.
  EXPECT_NEAR(Conf(f, 80, 60), 0.97 * std::exp(-0.18 * 3.0), 1e-4);
}

TEST(SegmentSynthetic, WithNoiseNearViewsAreConfidentAndFarViewsAreNot) {
  const PinholeCamera cam = SmallCamera();
  const NoiseModel m = DefaultModel();
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    const auto near = Segment(m, Uniform(cam, kWall), PlaneDepth(cam, 0, 1, 1.0), seed);
    EXPECT_GE(InteriorMean(near, 4), 0.9) << seed;
    const auto far = Segment(m, Uniform(cam, kWall), PlaneDepth(cam, 0, 1, 4.5), seed);
    int below = 0;
    for (const uint16_t c : far.confidence.data) below += DecodeUnit(c) < 0.7F ? 1 : 0;
    EXPECT_GT(below, 0.9 * static_cast<double>(far.confidence.data.size())) << seed;
  }
}

TEST(SegmentSynthetic, GrazingAngleLowersConfidence) {
  const PinholeCamera cam = SmallCamera();
  // A plane through (0, 0, 2) m whose normal is 60° off the optical axis at the centre pixel.
  const double a = std::numbers::pi / 3;
  const auto tilted =
      Segment(Noiseless(), Uniform(cam, kWall), PlaneDepth(cam, std::sin(a), std::cos(a), 2));
  const auto head_on = Segment(Noiseless(), Uniform(cam, kWall), PlaneDepth(cam, 0, 1, 2));
  // f_dist(2) = 0.97 · exp(-0.18 · 0.5) = 0.8865; f_angle(60°) = 0.5^0.4 = 0.7579.
  EXPECT_NEAR(Conf(head_on, 80, 60), 0.8865, 1e-3);
  EXPECT_NEAR(Conf(tilted, 80, 60), 0.8865 * std::pow(0.5, 0.4), 5e-3);  // 0.6719
}

TEST(SegmentSynthetic, ConfidenceDropsNearLabelBoundaries) {
  const PinholeCamera cam = SmallCamera();
  ImageU8 labels = Uniform(cam, kWall);
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 80; x < cam.width; ++x) labels.at(x, y) = kChair;
  }
  const auto f = Segment(Noiseless(), labels, PlaneDepth(cam, 0, 1, 1.0));
  // On the boundary b = 0: f_boundary = 1 - 0.5 = 0.5. At 4 px in a 160 px image the width is
  // 6 · 160 / 640 = 1.5 px: 1 - 0.5 · exp(-4 / 1.5) = 0.9653.
  EXPECT_NEAR(Conf(f, 79, 60), 0.97 * 0.5, 1e-3);
  EXPECT_NEAR(Conf(f, 80, 60), 0.97 * 0.5, 1e-3);
  EXPECT_NEAR(Conf(f, 75, 60), 0.97 * (1 - 0.5 * std::exp(-4 / 1.5)), 1e-3);
  EXPECT_EQ(f.labels.at(75, 60), kWall);
  EXPECT_EQ(f.labels.at(85, 60), kChair);
}

TEST(SegmentSynthetic, NoDepthOrNoLabelGivesNothing) {
  const PinholeCamera cam = SmallCamera();
  ImageU8 labels = Uniform(cam, kWall);
  ImageU16 depth = PlaneDepth(cam, 0, 1, 1.0);
  labels.at(10, 10) = 0;
  depth.at(20, 20) = 0;
  const auto f = Segment(DefaultModel(), labels, depth);
  for (const auto& [x, y] : {std::pair{10, 10}, std::pair{20, 20}}) {
    EXPECT_EQ(f.labels.at(x, y), 0);
    EXPECT_EQ(f.confidence.at(x, y), 0);
    for (int k = 0; k < kTopK; ++k) {
      EXPECT_EQ(f.topk_class.at(x, y, k), 0);
      EXPECT_EQ(f.topk_prob.at(x, y, k), 0);
    }
  }
}

// A chair seen from 5 m over many frames: confusions happen, only to chair's partners, whole
// regions at a time, with the true class as rank 2; never when confidence is high.
TEST(SegmentSynthetic, ConfusionsGoOnlyToPartnersAndOnlyAtLowConfidence) {
  const PinholeCamera cam = SmallCamera();
  const NoiseModel m = DefaultModel();
  const std::set<int> partners = {*Ade20k().Find("armchair") + 1,
                                  *Ade20k().Find("swivel chair") + 1, *Ade20k().Find("seat") + 1};
  int confused_frames = 0;
  for (int frame = 0; frame < 40; ++frame) {
    const std::string ts = std::to_string(frame) + ".000000";
    const auto far = Segment(m, Uniform(cam, kChair), PlaneDepth(cam, 0, 1, 5.0), 1, ts);
    bool confused = false;
    for (int y = 0; y < cam.height; ++y) {
      for (int x = 0; x < cam.width; ++x) {
        const int label = far.labels.at(x, y);
        if (label == kChair) {
          EXPECT_TRUE(partners.contains(far.topk_class.at(x, y, 1))) << x << "," << y;
          continue;
        }
        confused = true;
        ASSERT_TRUE(partners.contains(label)) << "label " << label << " at " << x << "," << y;
        EXPECT_EQ(far.topk_class.at(x, y, 1), kChair);
        // Region-coherent: a 40 px cell (160 px at 640) is confused as a whole.
        EXPECT_EQ(far.labels.at(x / 40 * 40, y / 40 * 40), label);
      }
    }
    confused_frames += confused ? 1 : 0;
    const auto near = Segment(m, Uniform(cam, kChair), PlaneDepth(cam, 0, 1, 1.0), 1, ts);
    for (const uint8_t label : near.labels.data) ASSERT_EQ(label, kChair);
  }
  EXPECT_GT(confused_frames, 5);
  EXPECT_LT(confused_frames, 40);
}

TEST(SegmentSynthetic, TopkRankOneIsTheLabelAndProbabilitiesSumToAtMostOne) {
  const PinholeCamera cam = SmallCamera();
  ImageU8 labels = Uniform(cam, kWall);
  for (int y = 40; y < 100; ++y) {
    for (int x = 30; x < 90; ++x) labels.at(x, y) = kChair;
  }
  for (const double z : {1.0, 3.0, 5.0}) {
    const auto f = Segment(DefaultModel(), labels, PlaneDepth(cam, 0.5, 1, z));
    for (int y = 0; y < cam.height; ++y) {
      for (int x = 0; x < cam.width; ++x) {
        EXPECT_EQ(f.topk_class.at(x, y, 0), f.labels.at(x, y));
        EXPECT_EQ(f.topk_prob.at(x, y, 0), f.confidence.at(x, y));
        EXPECT_GE(f.topk_prob.at(x, y, 0), f.topk_prob.at(x, y, 1));
        EXPECT_GE(f.topk_prob.at(x, y, 1), f.topk_prob.at(x, y, 2));
        EXPECT_LE(f.topk_prob.at(x, y, 0) + f.topk_prob.at(x, y, 1) + f.topk_prob.at(x, y, 2),
                  65535);
      }
    }
  }
}

TEST(SegmentSynthetic, SameFrameGivesSameOutputOtherSeedOrFrameDoesNot) {
  const PinholeCamera cam = SmallCamera();
  const NoiseModel m = DefaultModel();
  const ImageU8 labels = Uniform(cam, kWall);
  const ImageU16 depth = PlaneDepth(cam, 0.3, 1, 3.0);
  const auto a = Segment(m, labels, depth, 1, "12.5");
  const auto b = Segment(m, labels, depth, 1, "12.5");
  EXPECT_EQ(a.confidence.data, b.confidence.data);
  EXPECT_EQ(a.labels.data, b.labels.data);
  EXPECT_EQ(a.topk_class.data, b.topk_class.data);
  EXPECT_EQ(a.topk_prob.data, b.topk_prob.data);
  EXPECT_NE(Segment(m, labels, depth, 2, "12.5").confidence.data, a.confidence.data);
  EXPECT_NE(Segment(m, labels, depth, 1, "12.6").confidence.data, a.confidence.data);
}

// A frame with four classes in tiles, a hole without depth and a plane slanting from 1.3 to
// beyond 6 m: every part of the model is at work (boundaries, grazing angles, low-confidence
// confusions, top-k).
std::pair<ImageU8, ImageU16> MixedFrame() {
  const PinholeCamera cam = SmallCamera();
  ImageU8 labels(cam.width, cam.height);
  constexpr uint8_t kClasses[] = {kWall, kChair, 8, 24};  // wall, chair, bed, sofa (id + 1)
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) labels.at(x, y) = kClasses[(x / 23 + y / 17) % 4];
  }
  ImageU16 depth = PlaneDepth(cam, 0.8, 1, 2.5);
  for (int y = 50; y < 60; ++y) {
    for (int x = 70; x < 95; ++x) depth.at(x, y) = 0;
  }
  return {labels, depth};
}

uint64_t Fnv1a(uint64_t hash, const void* data, size_t bytes) {
  for (size_t i = 0; i < bytes; ++i) {
    hash ^= static_cast<const unsigned char*>(data)[i];
    hash *= 1099511628211ULL;
  }
  return hash;
}

TEST(SegmentSynthetic, OutputOfAFixedFrameIsPinned) {
  // The hash of every stored image of MixedFrame under the shipped model, computed when the
  // implementation was first written: a faster rewrite must give the same bytes (flights and maps
  // already recorded are re-segmented to the same result).
  const auto [labels, depth] = MixedFrame();
  const FrameSegmentation f = Segment(DefaultModel(), labels, depth, 3, "41.200000");
  uint64_t hash = 14695981039346656037ULL;
  hash = Fnv1a(hash, f.labels.data.data(), f.labels.data.size());
  hash = Fnv1a(hash, f.confidence.data.data(), f.confidence.data.size() * 2);
  hash = Fnv1a(hash, f.topk_class.data.data(), f.topk_class.data.size());
  hash = Fnv1a(hash, f.topk_prob.data.data(), f.topk_prob.data.size() * 2);
  std::set<uint8_t> seen(f.labels.data.begin(), f.labels.data.end());
  EXPECT_GT(seen.size(), 5U);  // the four classes, none, and at least one confusion
  EXPECT_EQ(hash, 0x16fb1a895875696aULL);
}

TEST(SegmentSynthetic, WithoutTopkLabelsAndConfidenceAreTheSame) {
  const auto [labels, depth] = MixedFrame();
  const NoiseModel m = DefaultModel();
  const uint64_t seed = FrameSeed(3, "41.200000");
  const FrameSegmentation full = SegmentSynthetic(m, SmallCamera(), labels, depth, seed, true);
  const FrameSegmentation bare = SegmentSynthetic(m, SmallCamera(), labels, depth, seed, false);
  EXPECT_TRUE(bare.topk_class.empty());
  EXPECT_TRUE(bare.topk_prob.empty());
  EXPECT_EQ(bare.labels.data, full.labels.data);
  EXPECT_EQ(bare.confidence.data, full.confidence.data);
}

TEST(SegmentSynthetic, FrameSeedIsStable) {
  // SplitMix64(FNV-1a(timestamp) ^ SplitMix64(seed)), values from an independent Python
  // implementation: outputs stay reproducible across builds and platforms.
  EXPECT_EQ(FrameSeed(1, "0.000000"), 0x308088b47c3e5d8eULL);
  EXPECT_EQ(FrameSeed(7, "1305031102.175304"), 0x57f97b35d9438d86ULL);
  EXPECT_NE(FrameSeed(1, "0.000000"), FrameSeed(2, "0.000000"));
  EXPECT_NE(FrameSeed(1, "0.000000"), FrameSeed(1, "0.200000"));
}

}  // namespace
}  // namespace semexp::segmentation
