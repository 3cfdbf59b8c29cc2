// Storing ranked classes: rank 1 = label/confidence, rounding never breaks order or sum ≤ 1.
#include "pipeline/segmentation/topk.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

namespace semexp::segmentation {
namespace {

TEST(SegmentTopk, StoresClassIdPlusOneAndRankOneAsLabel) {
  FrameSegmentation f = EmptyFrame(2, 1, true);
  Ranked r;
  r.cls = {19, 30, -1};
  r.prob = {0.75F, 0.25F, 0.0F};
  SetPixel(f, 1, 0, r);
  EXPECT_EQ(f.labels.at(1, 0), 20);
  EXPECT_EQ(f.confidence.at(1, 0), 49151);  // round(0.75 × 65535)
  EXPECT_EQ(f.topk_class.at(1, 0, 1), 31);
  EXPECT_EQ(f.topk_prob.at(1, 0, 1), 16384);
  EXPECT_EQ(f.topk_class.at(1, 0, 2), 0);
  EXPECT_EQ(f.topk_prob.at(1, 0, 2), 0);
  EXPECT_EQ(f.labels.at(0, 0), 0);  // untouched pixel: none
}

TEST(SegmentTopk, RoundingNeverPushesTheSumAboveOne) {
  FrameSegmentation f = EmptyFrame(1, 1, true);
  Ranked r;
  r.cls = {1, 2, 3};
  // Each rounds up: 0.50001 → 32768.2, but the three must still fit in 65535.
  r.prob = {0.500004F, 0.300004F, 0.200004F};
  SetPixel(f, 0, 0, r);
  EXPECT_LE(f.topk_prob.at(0, 0, 0) + f.topk_prob.at(0, 0, 1) + f.topk_prob.at(0, 0, 2), 65535);
  EXPECT_EQ(f.topk_prob.at(0, 0, 0), f.confidence.at(0, 0));
}

TEST(SegmentTopk, RanksNeverIncrease) {
  FrameSegmentation f = EmptyFrame(1, 1, true);
  Ranked r;
  r.cls = {1, 2, 3};
  r.prob = {0.3F, 0.4F, 0.2F};  // out of order input is capped, not reordered
  SetPixel(f, 0, 0, r);
  EXPECT_EQ(f.topk_prob.at(0, 0, 1), f.topk_prob.at(0, 0, 0));
}

TEST(SegmentTopk, WithoutTopkImagesOnlyLabelAndConfidence) {
  FrameSegmentation f = EmptyFrame(1, 1, false);
  Ranked r;
  r.cls = {0, -1, -1};
  r.prob = {1.0F, 0, 0};
  SetPixel(f, 0, 0, r);
  EXPECT_EQ(f.labels.at(0, 0), 1);
  EXPECT_EQ(f.confidence.at(0, 0), 65535);
  EXPECT_TRUE(f.topk_class.empty());
}

TEST(SegmentTopk, EncodeUnitRoundsHalfAwayFromZeroLikeLround) {
  // Every 257th float of (0, 1), the floats nearest each k + 0.5, and the edges.
  auto reference = [](float v) {
    if (!std::isfinite(v) || v <= 0) return uint16_t{0};
    if (v >= 1) return uint16_t{65535};
    return static_cast<uint16_t>(std::lround(static_cast<double>(v) * 65535.0));
  };
  int checked = 0;
  for (uint32_t bits = 1; bits < 0x3f800000U; bits += 257) {
    float v = 0;
    std::memcpy(&v, &bits, sizeof v);
    ASSERT_EQ(EncodeUnit(v), reference(v)) << v;
    ++checked;
  }
  for (int k = 0; k < 65535; ++k) {
    const auto tie = static_cast<float>((k + 0.5) / 65535.0);
    ASSERT_EQ(EncodeUnit(tie), reference(tie)) << k;
  }
  EXPECT_GT(checked, 4000000);
  EXPECT_EQ(EncodeUnit(0.5F), 32768);  // 32767.5, the one tie a float in (0, 1) can give, goes up
  EXPECT_EQ(EncodeUnit(-0.0F), 0);
  EXPECT_EQ(EncodeUnit(std::numeric_limits<float>::quiet_NaN()), 0);
  EXPECT_EQ(EncodeUnit(std::numeric_limits<float>::infinity()), 0);
  EXPECT_EQ(EncodeUnit(1.5F), 65535);
}

}  // namespace
}  // namespace semexp::segmentation
