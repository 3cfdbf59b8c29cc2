// Binary PCD writing and reading: exact round trips, the header we promise, and clear errors.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <iostream>

#include "pipeline/cloud/cloud.h"
#include "pipeline/core/error.h"
#include "pipeline/core/fs.h"
#include "tests/cloud/cloud_fixtures.h"
#include "tests/support/temp_dir.h"

namespace semexp::cloud {
namespace {

using testing::ReadText;
using testing::TempDir;
using testing::WriteText;

void ExpectSamePoints(const AnnotatedCloud& a, const AnnotatedCloud& b) {
  ASSERT_EQ(a.points.size(), b.points.size());
  ASSERT_EQ(a.has_topk, b.has_topk);
  for (size_t i = 0; i < a.points.size(); ++i) {
    const AnnotatedPoint& p = a.points[i];
    const AnnotatedPoint& q = b.points[i];
    // Bitwise: the file holds the floats themselves.
    EXPECT_EQ(std::memcmp(p.p_W.data(), q.p_W.data(), sizeof(float) * 3), 0) << i;
    EXPECT_EQ(p.label, q.label) << i;
    EXPECT_EQ(p.confidence, q.confidence) << i;
    EXPECT_EQ(p.label_alt, q.label_alt) << i;
    EXPECT_EQ(p.confidence_alt, q.confidence_alt) << i;
  }
}

TEST(Pcd, RoundTripIsExactIncludingTheViewpoint) {
  TempDir dir;
  for (bool topk : {false, true}) {
    AnnotatedCloud cloud = fixtures::SampleCloud(topk);
    cloud.T_W_C.linear() =
        Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
    const fs::path path = dir / (topk ? "topk.pcd" : "plain.pcd");
    WriteCloud(path, cloud, fixtures::Labels());
    const AnnotatedCloud back = ReadCloud(path);
    ExpectSamePoints(cloud, back);
    // The sensor origin survives to the last bit: fusion ray-casts from it.
    EXPECT_EQ(back.T_W_C.translation(), cloud.T_W_C.translation());
    EXPECT_TRUE(back.T_W_C.linear().isApprox(cloud.T_W_C.linear(), 1e-15));
  }
}

TEST(Pcd, WritesTheDocumentedHeaderAndLayout) {
  TempDir dir;
  const AnnotatedCloud cloud = fixtures::SampleCloud(false);
  WriteCloud(dir / "a.pcd", cloud, fixtures::Labels());
  const std::string bytes = ReadText(dir / "a.pcd");
  const std::string header =
      "# .PCD v0.7 - Point Cloud Data file format\n"
      "VERSION 0.7\n"
      "FIELDS x y z rgb label confidence\n"
      "SIZE 4 4 4 4 4 4\n"
      "TYPE F F F F U F\n"
      "COUNT 1 1 1 1 1 1\n"
      "WIDTH 4\n"
      "HEIGHT 1\n"
      "VIEWPOINT 1.2345678901234567 -20.5 0.1 " +
      fixtures::kViewpointQuaternion +
      "\n"
      "POINTS 4\n"
      "DATA binary\n";
  ASSERT_EQ(bytes.substr(0, header.size()), header);
  ASSERT_EQ(bytes.size(), header.size() + 4 * 24);
  // Point 1 (label 3 = ADE20K id 2, "sky" (6, 230, 230)): x y z, rgb as PCL packs it, label, conf.
  const char* p1 = bytes.data() + header.size() + 24;
  float x = 0;
  uint32_t rgb = 0;
  uint32_t label = 0;
  float conf = 0;
  std::memcpy(&x, p1, 4);
  std::memcpy(&rgb, p1 + 12, 4);
  std::memcpy(&label, p1 + 16, 4);
  std::memcpy(&conf, p1 + 20, 4);
  EXPECT_EQ(x, cloud.points[1].p_W.x());
  EXPECT_EQ(rgb, 0xFF06E6E6U);
  EXPECT_EQ(label, 3U);
  EXPECT_EQ(conf, 0.25F);
  // Label 0 is white.
  std::memcpy(&rgb, bytes.data() + header.size() + 3 * 24 + 12, 4);
  EXPECT_EQ(rgb, 0xFFFFFFFFU);
}

TEST(Pcd, TopKFieldsFollowTheBaseFields) {
  TempDir dir;
  WriteCloud(dir / "a.pcd", fixtures::SampleCloud(true), fixtures::Labels());
  const std::string bytes = ReadText(dir / "a.pcd");
  EXPECT_NE(bytes.find("\nFIELDS x y z rgb label confidence label_2 confidence_2 label_3 "
                       "confidence_3\nSIZE 4 4 4 4 4 4 4 4 4 4\nTYPE F F F F U F U F U F\n"),
            std::string::npos);
}

TEST(Pcd, SameCloudGivesSameBytes) {
  TempDir dir;
  WriteCloud(dir / "a.pcd", fixtures::SampleCloud(true), fixtures::Labels());
  WriteCloud(dir / "b.pcd", fixtures::SampleCloud(true), fixtures::Labels());
  EXPECT_EQ(Sha256File(dir / "a.pcd"), Sha256File(dir / "b.pcd"));
}

TEST(Pcd, ReadingIntoAUsedCloudReplacesEverything) {
  TempDir dir;
  WriteCloud(dir / "topk.pcd", fixtures::SampleCloud(true), fixtures::Labels());
  AnnotatedCloud plain = fixtures::SampleCloud(false);
  plain.points.pop_back();
  WriteCloud(dir / "plain.pcd", plain, fixtures::Labels());
  AnnotatedCloud reused;
  ReadCloud(dir / "topk.pcd", reused);
  ASSERT_TRUE(reused.has_topk);
  ReadCloud(dir / "plain.pcd", reused);
  ExpectSamePoints(plain, reused);  // including label_alt / confidence_alt back to 0
}

TEST(Pcd, EmptyCloudRoundTrips) {
  TempDir dir;
  AnnotatedCloud cloud;
  cloud.T_W_C = CameraFromYaw({1, 2, 3}, 0.5);
  WriteCloud(dir / "empty.pcd", cloud, fixtures::Labels());
  const AnnotatedCloud back = ReadCloud(dir / "empty.pcd");
  EXPECT_TRUE(back.points.empty());
  EXPECT_EQ(back.T_W_C.translation(), cloud.T_W_C.translation());
}

TEST(Pcd, WriterRejectsLabelsOutsideTheLabelSet) {
  TempDir dir;
  AnnotatedCloud cloud = fixtures::SampleCloud(false);
  cloud.points[2].label = 151;  // ADE20K has ids 0..149, i.e. labels 1..150
  try {
    WriteCloud(dir / "a.pcd", cloud, fixtures::Labels());
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.file(), (dir / "a.pcd").string());
    EXPECT_EQ(e.field(), "point 2 label");
  }
  EXPECT_FALSE(fs::exists(dir / "a.pcd"));
}

TEST(Pcd, ReaderAcceptsOtherFieldOrdersAndExtraFields) {
  TempDir dir;
  // A PCD as another tool might write it: extra fields, another order, HEIGHT 2.
  std::string bytes =
      "# .PCD v0.7\nVERSION .7\nFIELDS label x intensity y z confidence rgb pad\n"
      "SIZE 4 4 4 4 4 4 4 1\nTYPE U F F F F F U U\nCOUNT 1 1 1 1 1 1 1 3\nWIDTH 1\nHEIGHT 2\n"
      "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA binary\n";
  for (int i = 0; i < 2; ++i) {
    const uint32_t label = 10 + i;
    const float xyz[3] = {1.5F + i, -2, 3};
    const float intensity = 99;
    const float conf = 0.5F;
    const uint32_t rgb = 0;
    char record[31] = {};
    std::memcpy(record, &label, 4);
    std::memcpy(record + 4, &xyz[0], 4);
    std::memcpy(record + 8, &intensity, 4);
    std::memcpy(record + 12, &xyz[1], 4);
    std::memcpy(record + 16, &xyz[2], 4);
    std::memcpy(record + 20, &conf, 4);
    std::memcpy(record + 24, &rgb, 4);
    bytes.append(record, sizeof(record));
  }
  WriteText(dir / "other.pcd", bytes);
  const AnnotatedCloud cloud = ReadCloud(dir / "other.pcd");
  ASSERT_EQ(cloud.points.size(), 2U);
  EXPECT_FALSE(cloud.has_topk);
  EXPECT_EQ(cloud.points[1].label, 11U);
  EXPECT_EQ(cloud.points[1].p_W, Eigen::Vector3f(2.5F, -2, 3));
  EXPECT_EQ(cloud.points[1].confidence, 0.5F);
}

struct BadPcd {
  const char* name;
  const char* from;  // replaced in a valid top-k cloud's bytes ("<truncate>": drop 10 bytes)
  const char* to;
  const char* expected;  // the whole message after "FILE: "
};
void PrintTo(const BadPcd& c, std::ostream* os) { *os << c.name; }

class PcdBadInput : public ::testing::TestWithParam<BadPcd> {};

TEST_P(PcdBadInput, ReaderNamesFileAndField) {
  const BadPcd& c = GetParam();
  TempDir dir;
  const fs::path path = dir / "0.2.pcd";
  WriteCloud(path, fixtures::SampleCloud(true), fixtures::Labels());
  std::string bytes = ReadText(path);
  const std::string from = c.from;
  if (from == "<truncate>") {
    bytes.resize(bytes.size() - 10);
  } else if (from == "<nan x of point 1>") {
    const float nan = std::nanf("");
    std::memcpy(bytes.data() + bytes.find("DATA binary\n") + 12 + 40, &nan, 4);
  } else if (from == "<empty>") {
    bytes.clear();
  } else if (from == "<cut before POINTS>") {
    bytes.resize(bytes.find("POINTS"));
  } else {
    const size_t at = bytes.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    bytes.replace(at, from.size(), c.to);
  }
  WriteText(path, bytes);
  try {
    ReadCloud(path);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), path.string() + ": " + c.expected);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, PcdBadInput,
    ::testing::Values(
        BadPcd{"missing_confidence", "label confidence label_2", "label intensity label_2",
               "fields: missing 'confidence'"},
        BadPcd{"partial_topk", "label_3 confidence_3", "ring confidence_3",
               "fields: missing 'label_3'"},
        BadPcd{"label_as_float", "TYPE F F F F U F", "TYPE F F F F F F",
               "field 'label': expected TYPE U SIZE 4 COUNT 1, got TYPE F SIZE 4 COUNT 1"},
        BadPcd{"x_as_double", "SIZE 4 4", "SIZE 8 4",
               "field 'x': expected TYPE F SIZE 4 COUNT 1, got TYPE F SIZE 8 COUNT 1"},
        BadPcd{"size_count_mismatch", "SIZE 4 4 4 4 4 4 4 4 4 4", "SIZE 4 4 4",
               "SIZE: expected one value per field (10)"},
        BadPcd{"missing_viewpoint", "VIEWPOINT", "# VIEWPOINT",
               "VIEWPOINT: missing (the sensor origin is required)"},
        BadPcd{"nan_viewpoint", "VIEWPOINT 1.2345678901234567", "VIEWPOINT nan",
               "header line 9 VIEWPOINT: expected finite numbers, got 'nan'"},
        BadPcd{"non_unit_viewpoint", "VIEWPOINT 1.2345678901234567 -20.5 0.1 ",
               "VIEWPOINT 1.2345678901234567 -20.5 0.1 2",
               "VIEWPOINT: qw qx qy qz is not a unit quaternion"},
        BadPcd{"ascii", "DATA binary", "DATA ascii",
               "DATA: expected binary, got 'ascii' (convert with pcl_convert_pcd_ascii_binary)"},
        BadPcd{"points_mismatch", "POINTS 4", "POINTS 5",
               "POINTS: expected WIDTH × HEIGHT = 4, got 5"},
        BadPcd{"unknown_key", "HEIGHT 1", "DEPTH 1", "header line 8: unknown key 'DEPTH'"},
        BadPcd{"truncated", "<truncate>", "",
               "DATA: truncated: 4 points of 40 bytes need more than the 150 after the header"},
        BadPcd{"nan_point", "<nan x of point 1>", "", "point 1 x y z: not finite"},
        BadPcd{"empty_file", "<empty>", "", "header: empty file"},
        BadPcd{"no_data_line", "<cut before POINTS>", "", "header: ends before its DATA line"}),
    [](const ::testing::TestParamInfo<BadPcd>& p) { return std::string(p.param.name); });

TEST(Pcd, MissingFileIsNamed) {
  try {
    ReadCloud("/nonexistent/clouds/0.2.pcd");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/clouds/0.2.pcd: file not found");
  }
}

TEST(Pcd, CloudPathIsUnderClouds) {
  EXPECT_EQ(CloudPath("runs/a", "0.200000"), fs::path("runs/a/clouds/0.200000.pcd"));
}

// Not a timed test (no assertion on speed): prints what one full frame costs.
TEST(Pcd, FullFrameRoundTrip) {
  TempDir dir;
  const AnnotatedCloud cloud = fixtures::FullFrameCloud(640, 480, true);
  const auto t0 = std::chrono::steady_clock::now();
  WriteCloud(dir / "frame.pcd", cloud, fixtures::Labels());
  const auto t1 = std::chrono::steady_clock::now();
  const AnnotatedCloud back = ReadCloud(dir / "frame.pcd");
  const auto t2 = std::chrono::steady_clock::now();
  ExpectSamePoints(cloud, back);
  const auto ms = [](auto d) { return std::chrono::duration<double, std::milli>(d).count(); };
  std::cout << "640x480 top-k cloud (" << fs::file_size(dir / "frame.pcd") / 1e6 << " MB): write "
            << ms(t1 - t0) << " ms, read " << ms(t2 - t1) << " ms\n";
}

}  // namespace
}  // namespace semexp::cloud
