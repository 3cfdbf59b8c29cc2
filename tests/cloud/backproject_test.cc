// Back-projection of depth pixels into world points, against hand-computed expectations.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "pipeline/cloud/cloud.h"
#include "pipeline/core/error.h"

namespace semexp::cloud {
namespace {

constexpr double kPi = std::numbers::pi;

// A 5×5 camera with round numbers: fx = fy = 100, principal point (2, 2), depth in millimetres.
PinholeCamera SmallCamera() {
  PinholeCamera c;
  c.width = 5;
  c.height = 5;
  c.fx = c.fy = 100;
  c.cx = c.cy = 2;
  c.depth_scale = 1000;
  c.min_range = 0.5;
  c.max_range = 4;
  return c;
}

ImageU16 OnePixel(int u, int v, uint16_t value) {
  ImageU16 depth(5, 5);
  depth.at(u, v) = value;
  return depth;
}

void ExpectNear(const Eigen::Vector3f& actual, const Eigen::Vector3d& expected) {
  EXPECT_NEAR(actual.x(), expected.x(), 1e-6) << actual.transpose();
  EXPECT_NEAR(actual.y(), expected.y(), 1e-6) << actual.transpose();
  EXPECT_NEAR(actual.z(), expected.z(), 1e-6) << actual.transpose();
}

struct PoseCase {
  const char* name;
  Transform T_W_C;
  Eigen::Vector3d expected_W;
};

// Pixel (4, 0) at 2 m: p_C = ((4 - 2) · 2 / 100, (0 - 2) · 2 / 100, 2) = (0.04, -0.04, 2), i.e.
// 2 m ahead, 4 cm right and 4 cm up. In the body frame (x ahead, y left, z up) p_B = (2, -0.04,
// 0.04); the cases rotate that by hand.
TEST(Backproject, KnownPixelLandsOnItsWorldPointForSeveralPoses) {
  const Eigen::Vector3d t(1, 2, 3);
  Transform down = Transform::Identity();  // looking straight down from 5 m, image x = world x
  down.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  down.translation() = Eigen::Vector3d(0, 0, 5);
  // 120° about (1, 1, 1): x → y, y → z, z → x, so p_W = t + (p_C.z, p_C.x, p_C.y).
  const Transform cyclic = MakeTransform(t, Eigen::Quaterniond(0.5, 0.5, 0.5, 0.5));
  const PoseCase cases[] = {
      {"yaw 0 (looking +x)", CameraFromYaw(t, 0), {1 + 2, 2 - 0.04, 3 + 0.04}},
      {"yaw 90 (looking +y)", CameraFromYaw(t, kPi / 2), {1 + 0.04, 2 + 2, 3 + 0.04}},
      {"yaw 180 (looking -x)", CameraFromYaw(t, kPi), {1 - 2, 2 + 0.04, 3 + 0.04}},
      {"yaw -90 (looking -y)", CameraFromYaw(t, -kPi / 2), {1 - 0.04, 2 - 2, 3 + 0.04}},
      {"looking down", down, {0.04, 0.04, 5 - 2}},
      {"general rotation", cyclic, {1 + 2, 2 + 0.04, 3 - 0.04}},
  };
  for (const PoseCase& c : cases) {
    SCOPED_TRACE(c.name);
    const AnnotatedCloud cloud =
        Backproject(SmallCamera(), c.T_W_C, OnePixel(4, 0, 2000), nullptr, AnnotateOptions{});
    ASSERT_EQ(cloud.points.size(), 1U);
    ExpectNear(cloud.points[0].p_W, c.expected_W);
    EXPECT_TRUE(cloud.T_W_C.isApprox(c.T_W_C));
  }
}

TEST(Backproject, CentrePixelLiesOnTheOpticalAxis) {
  // yaw 45°: 3 m along (cos 45°, sin 45°, 0) from the camera centre.
  const Transform T_W_C = CameraFromYaw({-1, 0.5, 1.2}, kPi / 4);
  const AnnotatedCloud cloud =
      Backproject(SmallCamera(), T_W_C, OnePixel(2, 2, 3000), nullptr, AnnotateOptions{});
  ASSERT_EQ(cloud.points.size(), 1U);
  const double d = 3 / std::sqrt(2.0);
  ExpectNear(cloud.points[0].p_W, {-1 + d, 0.5 + d, 1.2});
}

TEST(Backproject, AgreesWithTheCameraModelOnEveryPixel) {
  const PinholeCamera camera = SmallCamera();
  const Transform T_W_C = MakeTransform(
      {0.3, -2, 1.5},
      Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized())));
  ImageU16 depth(5, 5);
  for (size_t i = 0; i < depth.data.size(); ++i)
    depth.data[i] = static_cast<uint16_t>(600 + 100 * i);
  const AnnotatedCloud cloud = Backproject(camera, T_W_C, depth, nullptr, AnnotateOptions{});
  ASSERT_EQ(cloud.points.size(), 25U);
  for (int v = 0; v < 5; ++v) {
    for (int u = 0; u < 5; ++u) {
      const double z = depth.at(u, v) / 1000.0;
      ExpectNear(cloud.points[static_cast<size_t>(v * 5 + u)].p_W,
                 T_W_C * camera.Backproject(u, v, z));
    }
  }
}

// One row of depths: 0 (no data), 0.4 m (< min_range), 0.5 m (= min), 4 m (= max), 4.001 m (far);
// and 1 m on the next row, to see the row-major order.
ImageU16 RangeDepth() {
  ImageU16 depth(5, 5);
  const uint16_t row[] = {0, 400, 500, 4000, 4001};
  for (int u = 0; u < 5; ++u) depth.at(u, 0) = row[u];
  depth.at(0, 1) = 1000;
  return depth;
}

segmentation::FrameSegmentation Uniform(uint8_t label, float confidence) {
  segmentation::FrameSegmentation seg;
  seg.labels = ImageU8(5, 5, 1, label);
  seg.confidence = ImageU16(5, 5, 1, segmentation::EncodeUnit(confidence));
  return seg;
}

TEST(Backproject, CarvesFarPointsWithoutLabelByDefault) {
  const auto seg = Uniform(8, 0.8F);
  const AnnotatedCloud cloud =
      Backproject(SmallCamera(), Transform::Identity(), RangeDepth(), &seg, AnnotateOptions{});
  ASSERT_EQ(cloud.points.size(), 4U);
  EXPECT_FALSE(cloud.has_topk);
  // Row-major: (2, 0), (3, 0), (4, 0), (0, 1). Identity pose: world = camera frame.
  ExpectNear(cloud.points[0].p_W, {0, -0.01, 0.5});
  ExpectNear(cloud.points[1].p_W, {0.04, -0.08, 4});
  ExpectNear(cloud.points[2].p_W, {0.08002, -0.08002, 4.001});
  ExpectNear(cloud.points[3].p_W, {-0.02, -0.01, 1});
  const float conf = segmentation::DecodeUnit(segmentation::EncodeUnit(0.8F));
  for (size_t i : {0, 1, 3}) {
    EXPECT_EQ(cloud.points[i].label, 8U);
    EXPECT_EQ(cloud.points[i].confidence, conf);
  }
  EXPECT_EQ(cloud.points[2].label, 0U);  // beyond max_range: only carves
  EXPECT_EQ(cloud.points[2].confidence, 0.0F);
}

TEST(Backproject, DropsFarPointsWhenAsked) {
  AnnotateOptions drop;
  drop.far = FarPoints::kDrop;
  const AnnotatedCloud cloud =
      Backproject(SmallCamera(), Transform::Identity(), RangeDepth(), nullptr, drop);
  ASSERT_EQ(cloud.points.size(), 3U);
  ExpectNear(cloud.points[1].p_W, {0.04, -0.08, 4});  // max_range itself is kept
  ExpectNear(cloud.points[2].p_W, {-0.02, -0.01, 1});
  for (const auto& p : cloud.points) EXPECT_EQ(p.label, 0U);  // no segmentation
}

TEST(Backproject, TakesRanksTwoAndThreeFromTopK) {
  auto seg = Uniform(8, 0.6F);
  seg.topk_class = ImageU8(5, 5, 3);
  seg.topk_prob = ImageU16(5, 5, 3);
  seg.topk_class.at(0, 1, 0) = 8;
  seg.topk_class.at(0, 1, 1) = 20;
  seg.topk_class.at(0, 1, 2) = 31;
  seg.topk_prob.at(0, 1, 0) = segmentation::EncodeUnit(0.6F);
  seg.topk_prob.at(0, 1, 1) = segmentation::EncodeUnit(0.3F);
  seg.topk_prob.at(0, 1, 2) = segmentation::EncodeUnit(0.1F);
  const AnnotatedCloud cloud =
      Backproject(SmallCamera(), Transform::Identity(), RangeDepth(), &seg, AnnotateOptions{});
  ASSERT_TRUE(cloud.has_topk);
  ASSERT_EQ(cloud.points.size(), 4U);
  const AnnotatedPoint& p = cloud.points[3];  // pixel (0, 1)
  EXPECT_EQ(p.label, 8U);
  EXPECT_EQ(p.label_alt, (std::array<uint32_t, 2>{20, 31}));
  EXPECT_NEAR(p.confidence_alt[0], 0.3F, 1e-4);
  EXPECT_NEAR(p.confidence_alt[1], 0.1F, 1e-4);
  EXPECT_EQ(cloud.points[2].label_alt, (std::array<uint32_t, 2>{0, 0}));  // far
}

TEST(Backproject, RejectsImagesOfAnotherSize) {
  const ImageU16 depth(4, 5);
  EXPECT_THROW(Backproject(SmallCamera(), Transform::Identity(), depth, nullptr, AnnotateOptions{}),
               Error);
  segmentation::FrameSegmentation seg = Uniform(1, 1);
  seg.labels = ImageU8(5, 4);
  try {
    Backproject(SmallCamera(), Transform::Identity(), RangeDepth(), &seg, AnnotateOptions{});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.field(), "segmentation labels");
  }
}

TEST(AnnotateOptions, CheckNamesTheOption) {
  EXPECT_NO_THROW(AnnotateOptions{}.Check());
  AnnotateOptions o;
  for (double bad : {-1.0, 0.0001, 11.0, std::nan("")}) {
    o = AnnotateOptions{};
    o.downsample = bad;
    try {
      o.Check();
      FAIL() << bad;
    } catch (const UsageError& e) {
      EXPECT_EQ(e.field(), "--downsample");
    }
  }
  o = AnnotateOptions{};
  o.far = FarPoints::kDrop;
  o.downsample = 0.15;
  EXPECT_NO_THROW(o.Check());
}

}  // namespace
}  // namespace semexp::cloud
