// Our PCDs are PCL's PCDs: PCL reads them field for field, our reader reads what PCL writes, and
// pcl-tools (pcl_pcd2ply) opens them. The only PCL code of the project lives here.
#include <gtest/gtest.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <cstdlib>
#include <cstring>

#include "pipeline/cloud/cloud.h"
#include "tests/cloud/cloud_fixtures.h"
#include "tests/support/temp_dir.h"

namespace semexp::cloud {
namespace {

using testing::ReadText;
using testing::TempDir;

constexpr const char* kPcd2Ply = "/usr/bin/pcl_pcd2ply";

pcl::PCLPointCloud2 PclRead(const fs::path& path, Eigen::Vector4f& origin,
                            Eigen::Quaternionf& orientation) {
  pcl::PCLPointCloud2 cloud;
  int version = 0;
  EXPECT_EQ(pcl::PCDReader().read(path.string(), cloud, origin, orientation, version), 0) << path;
  return cloud;
}

TEST(PclInterop, PclReadsOurFieldsValuesAndViewpoint) {
  TempDir dir;
  const AnnotatedCloud ours = fixtures::SampleCloud(true);
  WriteCloud(dir / "a.pcd", ours, fixtures::Labels());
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
  // The point data is ours byte for byte.
  const std::string bytes = ReadText(dir / "a.pcd");
  ASSERT_EQ(cloud.data.size(), 4U * 40);
  EXPECT_EQ(std::memcmp(cloud.data.data(), bytes.data() + bytes.size() - cloud.data.size(),
                        cloud.data.size()),
            0);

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

TEST(PclInterop, PclReadsAnEmptyCloud) {
  TempDir dir;
  WriteCloud(dir / "empty.pcd", AnnotatedCloud{}, fixtures::Labels());
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  const pcl::PCLPointCloud2 cloud = PclRead(dir / "empty.pcd", origin, orientation);
  EXPECT_EQ(cloud.width * cloud.height, 0U);
}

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

TEST(PclInterop, Pcd2PlyOpensOurClouds) {
  if (!fs::exists(kPcd2Ply)) GTEST_SKIP() << kPcd2Ply << " not installed (pcl-tools)";
  TempDir dir;
  for (bool topk : {false, true}) {
    WriteCloud(dir / "a.pcd", fixtures::SampleCloud(topk), fixtures::Labels());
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
