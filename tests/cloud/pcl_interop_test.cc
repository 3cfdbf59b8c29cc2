// Our PCDs are PCL's PCDs, binary and binary_compressed: PCL reads them field for field, our
// reader reads what PCL writes, and pcl-tools (pcl_pcd2ply) opens them. The only PCL code of the
// project lives here.
#include <gtest/gtest.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <pcl/register_point_struct.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "pipeline/cloud/cloud.h"
#include "pipeline/io/pcd.h"
#include "tests/cloud/cloud_fixtures.h"
#include "tests/support/temp_dir.h"

// The annotated point as a PCL point type (registered at global scope, as PCL's macro needs).
struct SemanticPointTopk {
  float x, y, z;
  float rgb;
  std::uint32_t label;
  float confidence;
  std::uint32_t label_2;
  float confidence_2;
  std::uint32_t label_3;
  float confidence_3;
};
POINT_CLOUD_REGISTER_POINT_STRUCT(
    SemanticPointTopk,
    (float, x, x)(float, y, y)(float, z, z)(float, rgb, rgb)(std::uint32_t, label,
                                                             label)(float, confidence, confidence)(
        std::uint32_t, label_2, label_2)(float, confidence_2,
                                         confidence_2)(std::uint32_t, label_3,
                                                       label_3)(float, confidence_3, confidence_3))

// Without top-k: the fields every cloud has.
struct SemanticPoint {
  float x, y, z;
  float rgb;
  std::uint32_t label;
  float confidence;
};
POINT_CLOUD_REGISTER_POINT_STRUCT(SemanticPoint,
                                  (float, x, x)(float, y, y)(float, z, z)(float, rgb, rgb)(
                                      std::uint32_t, label, label)(float, confidence, confidence))

namespace semexp::cloud {

using namespace semexp::io;  // the file formats under test
namespace {

using testing::ReadText;
using testing::TempDir;

constexpr const char* kPcd2Ply = "/usr/bin/pcl_pcd2ply";
constexpr PcdData kBothData[] = {PcdData::kBinary, PcdData::kBinaryCompressed};

// The payload of our binary file: the records PCL must hold in PCLPointCloud2::data.
std::string BinaryRecords(const fs::path& path) {
  const std::string bytes = ReadText(path);
  return bytes.substr(bytes.find("DATA binary\n") + 12);
}

pcl::PCLPointCloud2 PclRead(const fs::path& path, Eigen::Vector4f& origin,
                            Eigen::Quaternionf& orientation) {
  pcl::PCLPointCloud2 cloud;
  int version = 0;
  EXPECT_EQ(pcl::PCDReader().read(path.string(), cloud, origin, orientation, version), 0) << path;
  return cloud;
}

class PclInteropData : public ::testing::TestWithParam<PcdData> {};

TEST_P(PclInteropData, PclReadsOurFieldsValuesAndViewpoint) {
  TempDir dir;
  const AnnotatedCloud ours = fixtures::SampleCloud(true);
  WriteCloud(dir / "a.pcd", ours, fixtures::Labels(), GetParam());
  WriteCloud(dir / "binary.pcd", ours, fixtures::Labels(), PcdData::kBinary);
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  const pcl::PCLPointCloud2 cloud = PclRead(dir / "a.pcd", origin, orientation);
  EXPECT_EQ(cloud.width, 4U);
  EXPECT_EQ(cloud.height, 1U);
  EXPECT_FALSE(cloud.is_bigendian);
  const std::vector<std::pair<std::string, uint8_t>> fields = {
      {"x", pcl::PCLPointField::FLOAT32},      {"y", pcl::PCLPointField::FLOAT32},
      {"z", pcl::PCLPointField::FLOAT32},      {"rgb", pcl::PCLPointField::FLOAT32},
      {"label", pcl::PCLPointField::UINT32},   {"confidence", pcl::PCLPointField::FLOAT32},
      {"label_2", pcl::PCLPointField::UINT32}, {"confidence_2", pcl::PCLPointField::FLOAT32},
      {"label_3", pcl::PCLPointField::UINT32}, {"confidence_3", pcl::PCLPointField::FLOAT32}};
  ASSERT_EQ(cloud.fields.size(), fields.size());
  for (size_t i = 0; i < fields.size(); ++i) {
    EXPECT_EQ(cloud.fields[i].name, fields[i].first);
    EXPECT_EQ(cloud.fields[i].datatype, fields[i].second) << fields[i].first;
    EXPECT_EQ(cloud.fields[i].offset, 4 * i);
  }
  // PCL holds the viewpoint as float.
  const Eigen::Vector3d t = ours.T_W_C.translation();
  EXPECT_EQ(origin.head<3>(), t.cast<float>());
  EXPECT_TRUE(orientation.toRotationMatrix().isApprox(ours.T_W_C.rotation().cast<float>(), 1e-6F));
  // The point data is ours byte for byte (PCL holds records, whatever the file's DATA).
  const std::string records = BinaryRecords(dir / "binary.pcd");
  ASSERT_EQ(cloud.data.size(), 4U * 40);
  ASSERT_EQ(records.size(), cloud.data.size());
  EXPECT_EQ(std::memcmp(cloud.data.data(), records.data(), records.size()), 0);

  // PCL's own XYZRGB view shows the class colours (ADE20K "sky" for label 3, white for none).
  pcl::PointCloud<pcl::PointXYZRGB> xyzrgb;
  pcl::fromPCLPointCloud2(cloud, xyzrgb);
  ASSERT_EQ(xyzrgb.size(), 4U);
  EXPECT_EQ(xyzrgb[1].x, ours.points[1].p_W.x());
  EXPECT_EQ(xyzrgb[1].r, 6);
  EXPECT_EQ(xyzrgb[1].g, 230);
  EXPECT_EQ(xyzrgb[1].b, 230);
  EXPECT_EQ(xyzrgb[3].r, 255);
  EXPECT_EQ(xyzrgb[3].g, 255);
  EXPECT_EQ(xyzrgb[3].b, 255);
}

TEST_P(PclInteropData, LoadPcdFileGivesOurValuesAsAPointType) {
  TempDir dir;
  const AnnotatedCloud ours = fixtures::FullFrameCloud(64, 48, true);
  WriteCloud(dir / "a.pcd", ours, fixtures::Labels(), GetParam());
  pcl::PointCloud<SemanticPointTopk> cloud;
  ASSERT_EQ(pcl::io::loadPCDFile((dir / "a.pcd").string(), cloud), 0);
  ASSERT_EQ(cloud.size(), ours.points.size());
  EXPECT_EQ(cloud.sensor_origin_.head<3>(), ours.T_W_C.translation().cast<float>());
  for (size_t i = 0; i < ours.points.size(); ++i) {
    const AnnotatedPoint& p = ours.points[i];
    const SemanticPointTopk& q = cloud[i];
    ASSERT_EQ(Eigen::Vector3f(q.x, q.y, q.z), p.p_W) << i;
    ASSERT_EQ(q.label, p.label) << i;
    ASSERT_EQ(q.confidence, p.confidence) << i;
    ASSERT_EQ(q.label_2, p.label_alt[0]) << i;
    ASSERT_EQ(q.confidence_2, p.confidence_alt[0]) << i;
    ASSERT_EQ(q.label_3, p.label_alt[1]) << i;
    ASSERT_EQ(q.confidence_3, p.confidence_alt[1]) << i;
  }
}

TEST_P(PclInteropData, PclReadsAnEmptyCloud) {
  TempDir dir;
  WriteCloud(dir / "empty.pcd", AnnotatedCloud{}, fixtures::Labels(), GetParam());
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  const pcl::PCLPointCloud2 cloud = PclRead(dir / "empty.pcd", origin, orientation);
  EXPECT_EQ(cloud.width * cloud.height, 0U);
}

INSTANTIATE_TEST_SUITE_P(Data, PclInteropData, ::testing::ValuesIn(kBothData),
                         [](const ::testing::TestParamInfo<PcdData>& p) {
                           return p.param == PcdData::kBinary ? "binary" : "binary_compressed";
                         });

TEST(PclInterop, OurReaderReadsWhatPclWrites) {
  TempDir dir;
  const AnnotatedCloud ours = fixtures::SampleCloud(true);
  WriteCloud(dir / "ours.pcd", ours, fixtures::Labels());
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  const pcl::PCLPointCloud2 cloud = PclRead(dir / "ours.pcd", origin, orientation);
  ASSERT_EQ(pcl::PCDWriter().writeBinary((dir / "pcl.pcd").string(), cloud, origin, orientation),
            0);
  const AnnotatedCloud back = ReadCloud(dir / "pcl.pcd");
  ASSERT_EQ(back.points.size(), ours.points.size());
  ASSERT_TRUE(back.has_topk);
  for (size_t i = 0; i < ours.points.size(); ++i) {
    EXPECT_EQ(back.points[i].p_W, ours.points[i].p_W);
    EXPECT_EQ(back.points[i].label, ours.points[i].label);
    EXPECT_EQ(back.points[i].label_alt, ours.points[i].label_alt);
    EXPECT_EQ(back.points[i].confidence_alt, ours.points[i].confidence_alt);
  }
  // PCL pads the file to whole pages (ignored) and prints the viewpoint with 6 significant digits:
  // close, but not the sensor origin itself.
  EXPECT_NEAR(back.T_W_C.translation().x(), ours.T_W_C.translation().x(), 1e-5);
  EXPECT_NE(back.T_W_C.translation().x(), ours.T_W_C.translation().x());
}

TEST(PclInterop, OurReaderReadsWhatPclCompresses) {
  TempDir dir;
  const AnnotatedCloud ours = fixtures::FullFrameCloud(64, 48, false);
  pcl::PointCloud<SemanticPoint> cloud;
  for (const AnnotatedPoint& p : ours.points) {
    const uint32_t rgb = 0xFF102030U;
    float rgb_float = 0;
    std::memcpy(&rgb_float, &rgb, 4);
    cloud.push_back({p.p_W.x(), p.p_W.y(), p.p_W.z(), rgb_float, p.label, p.confidence});
  }
  cloud.sensor_origin_ = Eigen::Vector4f(0.5F, 1.5F, 1.25F, 0);
  cloud.sensor_orientation_ = Eigen::Quaternionf(ours.T_W_C.rotation().cast<float>());
  const fs::path path = dir / "pcl.pcd";
  ASSERT_EQ(pcl::io::savePCDFileBinaryCompressed(path.string(), cloud), 0);
  ASSERT_NE(ReadText(path).find("\nDATA binary_compressed\n"), std::string::npos);
  const AnnotatedCloud back = ReadCloud(path);
  ASSERT_EQ(back.points.size(), ours.points.size());
  EXPECT_FALSE(back.has_topk);
  for (size_t i = 0; i < ours.points.size(); ++i) {
    ASSERT_EQ(back.points[i].p_W, ours.points[i].p_W) << i;
    ASSERT_EQ(back.points[i].label, ours.points[i].label) << i;
    ASSERT_EQ(back.points[i].confidence, ours.points[i].confidence) << i;
  }
  EXPECT_EQ(back.T_W_C.translation(), Eigen::Vector3d(0.5, 1.5, 1.25));
  EXPECT_TRUE(back.T_W_C.linear().isApprox(ours.T_W_C.linear(), 1e-5));
}

TEST(PclInterop, Pcd2PlyOpensOurClouds) {
  if (!fs::exists(kPcd2Ply)) GTEST_SKIP() << kPcd2Ply << " not installed (pcl-tools)";
  TempDir dir;
  for (const auto& [data, topk] : {std::pair{PcdData::kBinary, false},
                                   {PcdData::kBinary, true},
                                   {PcdData::kBinaryCompressed, false},
                                   {PcdData::kBinaryCompressed, true}}) {
    WriteCloud(dir / "a.pcd", fixtures::SampleCloud(topk), fixtures::Labels(), data);
    const std::string cmd = std::string(kPcd2Ply) + " " + (dir / "a.pcd").string() + " " +
                            (dir / "a.ply").string() + " >/dev/null 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    const std::string ply = ReadText(dir / "a.ply");
    EXPECT_EQ(ply.rfind("ply\n", 0), 0U);
    EXPECT_NE(ply.find("element vertex 4\n"), std::string::npos) << ply.substr(0, 400);
  }
}

}  // namespace
}  // namespace semexp::cloud
