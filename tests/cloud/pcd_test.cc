// PCD writing and reading, DATA binary and binary_compressed: exact round trips, the header and
// layouts we promise, the same bytes every time, and clear errors.
#include <gtest/gtest.h>
#include <liblzf/lzf.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <iostream>

#include "pipeline/cloud/cloud.h"
#include "pipeline/io/pcd.h"
#include "pipeline/core/error.h"
#include "pipeline/core/fs.h"
#include "tests/cloud/cloud_fixtures.h"
#include "tests/support/temp_dir.h"

namespace semexp::cloud {

using namespace semexp::io;  // the file formats under test
namespace {

using testing::ReadText;
using testing::TempDir;
using testing::WriteText;

constexpr PcdData kBothData[] = {PcdData::kBinary, PcdData::kBinaryCompressed};

std::string Name(PcdData data) { return data == PcdData::kBinary ? "binary" : "compressed"; }

template <typename T>
T Load(const char* at) {
  T value;
  std::memcpy(&value, at, sizeof(T));
  return value;
}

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
  for (PcdData data : kBothData) {
    for (bool topk : {false, true}) {
      SCOPED_TRACE(Name(data) + (topk ? " top-k" : ""));
      AnnotatedCloud cloud = fixtures::SampleCloud(topk);
      cloud.T_W_C.linear() =
          Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
      const fs::path path = dir / (Name(data) + (topk ? "_topk.pcd" : "_plain.pcd"));
      WriteCloud(path, cloud, fixtures::Labels(), data);
      const AnnotatedCloud back = ReadCloud(path);
      ExpectSamePoints(cloud, back);
      // The sensor origin survives to the last bit: fusion ray-casts from it.
      EXPECT_EQ(back.T_W_C.translation(), cloud.T_W_C.translation());
      EXPECT_TRUE(back.T_W_C.linear().isApprox(cloud.T_W_C.linear(), 1e-15));
    }
  }
}

TEST(Pcd, FullFramesRoundTripInBothFormats) {
  TempDir dir;
  for (PcdData data : kBothData) {
    for (bool topk : {false, true}) {
      SCOPED_TRACE(Name(data) + (topk ? " top-k" : ""));
      const AnnotatedCloud cloud = fixtures::FullFrameCloud(64, 48, topk);
      WriteCloud(dir / "frame.pcd", cloud, fixtures::Labels(), data);
      ExpectSamePoints(cloud, ReadCloud(dir / "frame.pcd"));
    }
  }
}

TEST(Pcd, WritesTheDocumentedHeaderAndLayout) {
  TempDir dir;
  const AnnotatedCloud cloud = fixtures::SampleCloud(false);
  WriteCloud(dir / "a.pcd", cloud, fixtures::Labels(), PcdData::kBinary);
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

// PCL's binary_compressed: the same header but for DATA, two sizes, then LZF bytes that
// decompress to the points field by field.
TEST(Pcd, CompressedIsTheBinaryHeaderThenLzfColumns) {
  TempDir dir;
  const AnnotatedCloud cloud = fixtures::SampleCloud(true);
  WriteCloud(dir / "binary.pcd", cloud, fixtures::Labels(), PcdData::kBinary);
  WriteCloud(dir / "compressed.pcd", cloud, fixtures::Labels());  // the default
  const std::string binary = ReadText(dir / "binary.pcd");
  const std::string bytes = ReadText(dir / "compressed.pcd");
  const size_t header_size = binary.find("DATA binary\n") + 12;
  const std::string header = binary.substr(0, header_size - 7) + "binary_compressed\n";
  ASSERT_EQ(bytes.substr(0, header.size()), header);
  const char* sizes = bytes.data() + header.size();
  const auto compressed = Load<uint32_t>(sizes);
  const auto uncompressed = Load<uint32_t>(sizes + 4);
  EXPECT_EQ(uncompressed, 4U * 40);
  ASSERT_EQ(bytes.size(), header.size() + 8 + compressed);  // no padding
  std::string columns(uncompressed, '\0');
  ASSERT_EQ(lzf_decompress(sizes + 8, compressed, columns.data(), uncompressed), uncompressed);
  // Field f of point i is at f × 4 × 4 + 4 × i in the columns, at f × 4 in the binary record.
  const char* records = binary.data() + header_size;
  for (size_t f = 0; f < 10; ++f) {
    for (size_t i = 0; i < 4; ++i) {
      EXPECT_EQ(Load<uint32_t>(columns.data() + f * 16 + 4 * i),
                Load<uint32_t>(records + 40 * i + 4 * f))
          << "field " << f << " point " << i;
    }
  }
  EXPECT_EQ(Load<uint32_t>(columns.data() + 4 * 16 + 4), 3U);  // label of point 1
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
  for (PcdData data : kBothData) {
    SCOPED_TRACE(Name(data));
    WriteCloud(dir / "a.pcd", fixtures::SampleCloud(true), fixtures::Labels(), data);
    WriteCloud(dir / "b.pcd", fixtures::SampleCloud(true), fixtures::Labels(), data);
    EXPECT_EQ(Sha256File(dir / "a.pcd"), Sha256File(dir / "b.pcd"));
  }
}

// LZF's hash table is left over from the last compression (on the stack); what was written
// before must not change the bytes, as in semexp-annotate's loop over frames.
TEST(Pcd, CompressedBytesDoNotDependOnEarlierClouds) {
  TempDir dir;
  const AnnotatedCloud frame = fixtures::FullFrameCloud(320, 240, true);
  AnnotatedCloud shifted = fixtures::FullFrameCloud(320, 240, true);
  for (AnnotatedPoint& p : shifted.points) p.p_W.z() += 0.25F;
  WriteCloud(dir / "alone.pcd", frame, fixtures::Labels());
  CloudWriter writer(fixtures::Labels(), PcdData::kBinaryCompressed);
  const AnnotatedCloud* const sequence[] = {&shifted, &frame, &shifted, &frame};
  for (const AnnotatedCloud* cloud : sequence) writer.Write(dir / "loop.pcd", *cloud);
  EXPECT_EQ(Sha256File(dir / "loop.pcd"), Sha256File(dir / "alone.pcd"));
}

TEST(Pcd, ReadingIntoAUsedCloudReplacesEverything) {
  TempDir dir;
  for (PcdData data : kBothData) {
    SCOPED_TRACE(Name(data));
    WriteCloud(dir / "topk.pcd", fixtures::SampleCloud(true), fixtures::Labels(), data);
    AnnotatedCloud plain = fixtures::SampleCloud(false);
    plain.points.pop_back();
    WriteCloud(dir / "plain.pcd", plain, fixtures::Labels(), data);
    AnnotatedCloud reused;
    ReadCloud(dir / "topk.pcd", reused);
    ASSERT_TRUE(reused.has_topk);
    ReadCloud(dir / "plain.pcd", reused);
    ExpectSamePoints(plain, reused);  // including label_alt / confidence_alt back to 0
  }
}

TEST(Pcd, EmptyCloudRoundTrips) {
  TempDir dir;
  for (PcdData data : kBothData) {
    SCOPED_TRACE(Name(data));
    AnnotatedCloud cloud;
    cloud.T_W_C = CameraFromYaw({1, 2, 3}, 0.5);
    WriteCloud(dir / "empty.pcd", cloud, fixtures::Labels(), data);
    AnnotatedCloud back = fixtures::SampleCloud(true);  // reused: ends up empty
    ReadCloud(dir / "empty.pcd", back);
    EXPECT_TRUE(back.points.empty());
    EXPECT_FALSE(back.has_topk);
    EXPECT_EQ(back.T_W_C.translation(), cloud.T_W_C.translation());
  }
  // Like PCL's: both sizes 0, no LZF bytes.
  EXPECT_EQ(ReadText(dir / "empty.pcd").substr(ReadText(dir / "empty.pcd").size() - 31),
            std::string("DATA binary_compressed\n") + std::string(8, '\0'));
}

TEST(Pcd, WriterRejectsLabelsOutsideTheLabelSet) {
  TempDir dir;
  AnnotatedCloud cloud = fixtures::SampleCloud(false);
  cloud.points[2].label = 151;  // ADE20K has ids 0..149, i.e. labels 1..150
  for (PcdData data : kBothData) {
    SCOPED_TRACE(Name(data));
    try {
      WriteCloud(dir / "a.pcd", cloud, fixtures::Labels(), data);
      FAIL() << "expected an error";
    } catch (const Error& e) {
      EXPECT_EQ(e.file(), (dir / "a.pcd").string());
      EXPECT_EQ(e.field(), "point 2 label");
    }
    EXPECT_FALSE(fs::exists(dir / "a.pcd"));
  }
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
  WriteCloud(path, fixtures::SampleCloud(true), fixtures::Labels(), PcdData::kBinary);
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
               "DATA: expected binary or binary_compressed, got 'ascii' (convert with "
               "pcl_convert_pcd_ascii_binary)"},
        BadPcd{"points_mismatch", "POINTS 4", "POINTS 5",
               "POINTS: expected WIDTH × HEIGHT = 4, got 5"},
        BadPcd{"unknown_key", "HEIGHT 1", "DEPTH 1", "header line 8: unknown key 'DEPTH'"},
        // 2^32 × 2^32 wrapped to 0 points: a header of no cloud read as an empty one.
        BadPcd{"width_height_overflow", "WIDTH 4\nHEIGHT 1", "WIDTH 4294967296\nHEIGHT 4294967296",
               "WIDTH: WIDTH × HEIGHT overflows 64 bits"},
        BadPcd{"truncated", "<truncate>", "",
               "DATA: truncated: 4 points of 40 bytes need more than the 150 after the header"},
        BadPcd{"nan_point", "<nan x of point 1>", "", "point 1 x y z: not finite"},
        BadPcd{"empty_file", "<empty>", "", "header: empty file"},
        BadPcd{"no_data_line", "<cut before POINTS>", "", "header: ends before its DATA line"}),
    [](const ::testing::TestParamInfo<BadPcd>& p) { return std::string(p.param.name); });

// A compressed top-k cloud of 4 points (160 bytes of columns) as WriteCloud writes it, split.
struct CompressedFile {
  explicit CompressedFile(const fs::path& path) {
    WriteCloud(path, fixtures::SampleCloud(true), fixtures::Labels());
    const std::string bytes = ReadText(path);
    const size_t data = bytes.find("DATA binary_compressed\n") + 23;
    header = bytes.substr(0, data);
    compressed = Load<uint32_t>(bytes.data() + data);
    uncompressed = Load<uint32_t>(bytes.data() + data + 4);
    lzf = bytes.substr(data + 8);
  }
  // The columns, changed by `edit`, compressed again.
  void EditColumns(const std::function<void(std::string&)>& edit) {
    std::string columns(uncompressed, '\0');
    ASSERT_EQ(lzf_decompress(lzf.data(), compressed, columns.data(), uncompressed), uncompressed);
    edit(columns);
    lzf.resize(2 * columns.size());
    compressed = lzf_compress(columns.data(), uncompressed, lzf.data(), lzf.size());
    ASSERT_GT(compressed, 0U);
    lzf.resize(compressed);
  }
  std::string Bytes() const {
    std::string sizes(8, '\0');
    std::memcpy(sizes.data(), &compressed, 4);
    std::memcpy(sizes.data() + 4, &uncompressed, 4);
    return header + sizes + lzf;
  }

  std::string header;  // up to and including the DATA line
  uint32_t compressed = 0;
  uint32_t uncompressed = 0;
  std::string lzf;
};

struct BadCompressed {
  const char* name;
  std::function<std::string(CompressedFile&)> make;  // the file's bytes
  const char* field;
  const char* message;  // part of the message
};
void PrintTo(const BadCompressed& c, std::ostream* os) { *os << c.name; }

class PcdBadCompressed : public ::testing::TestWithParam<BadCompressed> {};

TEST_P(PcdBadCompressed, ReaderNamesFileAndDataField) {
  const BadCompressed& c = GetParam();
  TempDir dir;
  const fs::path path = dir / "0.2.pcd";
  CompressedFile file(path);
  ASSERT_EQ(file.uncompressed, 160U);
  WriteText(path, c.make(file));
  try {
    AnnotatedCloud reused = fixtures::SampleCloud(false);
    ReadCloud(path, reused);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.file(), path.string());
    EXPECT_EQ(e.field(), c.field);
    EXPECT_NE(e.message().find(c.message), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);  // one line
  }
}

// Literal runs only: the simplest valid LZF stream (a control byte n - 1, then n ≤ 32 bytes).
std::string LzfLiterals(const std::string& bytes) {
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 32) {
    const std::string run = bytes.substr(i, 32);
    out += static_cast<char>(run.size() - 1);
    out += run;
  }
  return out;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, PcdBadCompressed,
    ::testing::Values(
        BadCompressed{"truncated",
                      [](CompressedFile& f) {
                        const std::string b = f.Bytes();
                        return b.substr(0, b.size() - 10);
                      },
                      "DATA", "is larger than the"},
        BadCompressed{"compressed_size_beyond_the_file",
                      [](CompressedFile& f) {
                        f.compressed = 0xFFFFFFF0U;
                        return f.Bytes();
                      },
                      "DATA", "compressed size 4294967280 is larger than the"},
        BadCompressed{"no_sizes", [](CompressedFile& f) { return f.header + "abc"; }, "DATA",
                      "truncated: binary_compressed needs 8 bytes of sizes, the file has 3 "
                      "after the header"},
        BadCompressed{"uncompressed_size_not_points_times_stride",
                      [](CompressedFile& f) {
                        f.uncompressed += 40;
                        return f.Bytes();
                      },
                      "DATA", "uncompressed size is 200 bytes, expected 4 points of 40 bytes"},
        BadCompressed{"points_not_matching_the_data",
                      [](CompressedFile& f) {
                        const size_t at = f.header.find("WIDTH 4\nHEIGHT 1");
                        f.header.replace(at, 7, "WIDTH 2");
                        f.header.replace(f.header.find("POINTS 4"), 8, "POINTS 2");
                        return f.Bytes();
                      },
                      "DATA", "uncompressed size is 160 bytes, expected 2 points of 40 bytes"},
        // tests/fuzz: 2 bytes of LZF claiming 2.4 GB of points allocated the 2.4 GB first.
        BadCompressed{"uncompressed_size_beyond_lzf_ratio",
                      [](CompressedFile& f) {
                        const size_t at = f.header.find("WIDTH 4\nHEIGHT 1");
                        f.header.replace(at, 7, "WIDTH 60000000");
                        f.header.replace(f.header.find("POINTS 4"), 8, "POINTS 60000000");
                        f.uncompressed = 2400000000U;
                        f.lzf = std::string(2, '\0');
                        f.compressed = 2;
                        return f.Bytes();
                      },
                      "DATA",
                      "uncompressed size 2400000000 cannot come from 2 bytes of LZF (at most 88x "
                      "as many)"},
        BadCompressed{"zero_compressed_size",
                      [](CompressedFile& f) {
                        f.compressed = 0;
                        return f.Bytes();
                      },
                      "DATA", "uncompressed size 160 cannot come from 0 bytes of LZF"},
        BadCompressed{"reference_before_the_start",
                      [](CompressedFile& f) {
                        f.lzf[0] = '\x20';  // a back reference as the first token
                        return f.Bytes();
                      },
                      "DATA", "LZF data is corrupt (lzf_decompress failed)"},
        BadCompressed{"decompresses_to_less",
                      [](CompressedFile& f) {
                        f.lzf = LzfLiterals(std::string(100, '\0'));
                        f.compressed = static_cast<uint32_t>(f.lzf.size());
                        return f.Bytes();
                      },
                      "DATA", "LZF data decompresses to 100 bytes, expected 160"},
        BadCompressed{"decompresses_to_more",
                      [](CompressedFile& f) {
                        f.lzf = LzfLiterals(std::string(192, '\0'));
                        f.compressed = static_cast<uint32_t>(f.lzf.size());
                        return f.Bytes();
                      },
                      "DATA", "LZF data decompresses to more than the 160 bytes expected"},
        BadCompressed{"nan_point",
                      [](CompressedFile& f) {
                        f.EditColumns([](std::string& columns) {
                          const float nan = std::nanf("");
                          std::memcpy(columns.data() + 16 + 4, &nan, 4);  // y of point 1
                        });
                        return f.Bytes();
                      },
                      "point 1 x y z", "not finite"},
        BadCompressed{"confidence_3_out_of_range",
                      [](CompressedFile& f) {
                        f.EditColumns([](std::string& columns) {
                          const float two = 2;
                          std::memcpy(columns.data() + 9 * 16 + 4 * 2, &two, 4);
                        });
                        return f.Bytes();
                      },
                      "point 2 confidence_2 confidence_3", "expected 0..1"}),
    [](const ::testing::TestParamInfo<BadCompressed>& p) { return std::string(p.param.name); });

// Columns written by hand (literal runs) read as the points: the layout is PCL's, not ours alone.
TEST(Pcd, ReaderReadsHandWrittenCompressedColumns) {
  TempDir dir;
  std::string columns;
  auto put = [&columns](auto value) {
    columns.append(reinterpret_cast<const char*>(&value), sizeof(value));
  };
  for (float x : {1.5F, -2.0F}) put(x);
  for (float y : {3.0F, 4.0F}) put(y);
  for (float z : {5.0F, 6.0F}) put(z);
  for (uint32_t rgb : {0U, 0U}) put(rgb);
  for (uint32_t label : {7U, 0U}) put(label);
  for (float conf : {0.5F, 0.0F}) put(conf);
  const std::string lzf = LzfLiterals(columns);
  std::string sizes(8, '\0');
  const auto compressed = static_cast<uint32_t>(lzf.size());
  const auto uncompressed = static_cast<uint32_t>(columns.size());
  std::memcpy(sizes.data(), &compressed, 4);
  std::memcpy(sizes.data() + 4, &uncompressed, 4);
  WriteText(dir / "hand.pcd",
            "VERSION 0.7\nFIELDS x y z rgb label confidence\nSIZE 4 4 4 4 4 4\n"
            "TYPE F F F U U F\nCOUNT 1 1 1 1 1 1\nWIDTH 2\nHEIGHT 1\n"
            "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA binary_compressed\n" +
                sizes + lzf);
  const AnnotatedCloud cloud = ReadCloud(dir / "hand.pcd");
  ASSERT_EQ(cloud.points.size(), 2U);
  EXPECT_EQ(cloud.points[0].p_W, Eigen::Vector3f(1.5F, 3, 5));
  EXPECT_EQ(cloud.points[1].p_W, Eigen::Vector3f(-2, 4, 6));
  EXPECT_EQ(cloud.points[0].label, 7U);
  EXPECT_EQ(cloud.points[0].confidence, 0.5F);
  EXPECT_EQ(cloud.points[1].label, 0U);
}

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

// Not a timed test (no assertion on speed): prints what one full frame costs (a synthetic one:
// it compresses better than a rendered frame).
TEST(Pcd, FullFrameRoundTrip) {
  TempDir dir;
  const AnnotatedCloud cloud = fixtures::FullFrameCloud(640, 480, true);
  for (PcdData data : kBothData) {
    CloudWriter writer(fixtures::Labels(), data);
    AnnotatedCloud back;
    writer.Write(dir / "warm.pcd", cloud);  // buffers as in a loop over frames
    ReadCloud(dir / "warm.pcd", back);
    const auto t0 = std::chrono::steady_clock::now();
    writer.Write(dir / "frame.pcd", cloud);
    const auto t1 = std::chrono::steady_clock::now();
    ReadCloud(dir / "frame.pcd", back);
    const auto t2 = std::chrono::steady_clock::now();
    ExpectSamePoints(cloud, back);
    const auto ms = [](auto d) { return std::chrono::duration<double, std::milli>(d).count(); };
    std::cout << "640x480 top-k cloud, " << Name(data) << " ("
              << fs::file_size(dir / "frame.pcd") / 1e6 << " MB): write " << ms(t1 - t0)
              << " ms, read " << ms(t2 - t1) << " ms\n";
  }
}

}  // namespace
}  // namespace semexp::cloud
