// Label-safe voxel downsampling: labels are chosen, never averaged.
#include <gtest/gtest.h>

#include "pipeline/cloud/cloud.h"

namespace semexp::cloud {
namespace {

AnnotatedPoint Point(float x, float y, float z, uint32_t label, float confidence) {
  AnnotatedPoint p;
  p.p_W = {x, y, z};
  p.label = label;
  p.confidence = confidence;
  return p;
}

TEST(VoxelDownsample, KeepsTheClassWithTheLargestSummedConfidence) {
  AnnotatedCloud cloud;
  cloud.T_W_C.translation() = Eigen::Vector3d(1, 2, 3);
  // Voxel (0, 0, 0) of size 1: class 5 sums 0.8, class 7 has the single most confident point.
  cloud.points = {Point(0.1F, 0.1F, 0.1F, 5, 0.4F), Point(0.5F, 0.5F, 0.5F, 7, 0.7F),
                  Point(0.3F, 0.3F, 0.1F, 5, 0.4F)};
  const AnnotatedCloud out = VoxelDownsample(cloud, 1.0);
  EXPECT_TRUE(out.T_W_C.isApprox(cloud.T_W_C));
  ASSERT_EQ(out.points.size(), 1U);
  EXPECT_EQ(out.points[0].label, 5U);
  EXPECT_FLOAT_EQ(out.points[0].confidence, 0.4F);
  // The mean of class 5's points only: the class 7 point does not pull it.
  EXPECT_FLOAT_EQ(out.points[0].p_W.x(), 0.2F);
  EXPECT_FLOAT_EQ(out.points[0].p_W.y(), 0.2F);
  EXPECT_FLOAT_EQ(out.points[0].p_W.z(), 0.1F);
}

TEST(VoxelDownsample, OneOutputPerVoxelSortedByKeyAcrossNegativeCoordinates) {
  AnnotatedCloud cloud;
  cloud.points = {Point(0.05F, 0, 0, 1, 0.5F), Point(-0.05F, 0, 0, 2, 0.5F),
                  Point(0.05F, -0.25F, 0, 3, 0.5F), Point(0.09F, 0.01F, 0.01F, 1, 0.9F)};
  const AnnotatedCloud out = VoxelDownsample(cloud, 0.1);
  // Keys: (0,0,0), (-1,0,0), (0,-3,0), (0,0,0) → sorted (-1,0,0), (0,-3,0), (0,0,0).
  ASSERT_EQ(out.points.size(), 3U);
  EXPECT_EQ(out.points[0].label, 2U);
  EXPECT_EQ(out.points[1].label, 3U);
  EXPECT_EQ(out.points[2].label, 1U);
  EXPECT_FLOAT_EQ(out.points[2].confidence, 0.7F);
  EXPECT_FLOAT_EQ(out.points[2].p_W.x(), 0.07F);
}

TEST(VoxelDownsample, BreaksTiesByCountThenSmallerLabel) {
  AnnotatedCloud by_count;
  by_count.points = {Point(0, 0, 0, 9, 0.6F), Point(0, 0, 0, 4, 0.3F), Point(0, 0, 0, 4, 0.3F)};
  EXPECT_EQ(VoxelDownsample(by_count, 1).points[0].label, 4U);
  AnnotatedCloud by_label;
  by_label.points = {Point(0, 0, 0, 9, 0.5F), Point(0, 0, 0, 4, 0.5F)};
  EXPECT_EQ(VoxelDownsample(by_label, 1).points[0].label, 4U);
  // Unlabelled points (no segmentation, or far points that only carve) group like a class.
  AnnotatedCloud unlabelled;
  unlabelled.points = {Point(0, 0, 0, 0, 0), Point(0.5F, 0, 0, 0, 0)};
  const AnnotatedCloud out = VoxelDownsample(unlabelled, 1);
  ASSERT_EQ(out.points.size(), 1U);
  EXPECT_EQ(out.points[0].label, 0U);
  EXPECT_FLOAT_EQ(out.points[0].p_W.x(), 0.25F);
}

TEST(VoxelDownsample, TopKIsTheMeanDistributionOfTheChosenPoints) {
  AnnotatedCloud cloud;
  cloud.has_topk = true;
  AnnotatedPoint a = Point(0, 0, 0, 5, 0.6F);
  a.label_alt = {7, 9};
  a.confidence_alt = {0.3F, 0.1F};
  AnnotatedPoint b = Point(0, 0, 0, 5, 0.5F);
  b.label_alt = {9, 7};
  b.confidence_alt = {0.35F, 0.1F};
  AnnotatedPoint c = Point(0, 0, 0, 7, 0.9F);  // loses: 0.9 < 1.1
  c.label_alt = {5, 2};
  c.confidence_alt = {0.05F, 0.05F};
  cloud.points = {a, b, c};
  const AnnotatedCloud out = VoxelDownsample(cloud, 1);
  ASSERT_TRUE(out.has_topk);
  ASSERT_EQ(out.points.size(), 1U);
  const AnnotatedPoint& p = out.points[0];
  EXPECT_EQ(p.label, 5U);
  EXPECT_FLOAT_EQ(p.confidence, 0.55F);
  // Class 9: (0.1 + 0.35) / 2 = 0.225; class 7: (0.3 + 0.1) / 2 = 0.2; class 2 never ranks.
  EXPECT_EQ(p.label_alt, (std::array<uint32_t, 2>{9, 7}));
  EXPECT_FLOAT_EQ(p.confidence_alt[0], 0.225F);
  EXPECT_FLOAT_EQ(p.confidence_alt[1], 0.2F);
}

TEST(VoxelDownsample, EmptyCloudStaysEmpty) {
  EXPECT_TRUE(VoxelDownsample(AnnotatedCloud{}, 0.15).points.empty());
}

}  // namespace
}  // namespace semexp::cloud
