// Storing ranked classes: rank 1 = label/confidence, rounding never breaks order or sum ≤ 1.
#include "pipeline/segmentation/topk.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace semexp::segmentation
