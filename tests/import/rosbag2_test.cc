// The ROS 2 bag importer against bags written here by an independent writer: its own CDR
// serializer, a .db3 through the sqlite3 C API and MCAP files with uncompressed, lz4 and zstd
// chunks through liblz4/libzstd, so a shared misreading of the formats cannot hide.

#include <gtest/gtest.h>
#include <lz4frame.h>
#include <sqlite3.h>
#include <sys/resource.h>
#include <unistd.h>
#include <zlib.h>
#include <zstd.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "pipeline/app/stage.h"
#include "pipeline/core/error.h"
#include "pipeline/db/database.h"
#include "pipeline/db/stage_run.h"
#include "pipeline/import/rosbag2/bag.h"
#include "pipeline/import/rosbag2/mcap.h"
#include "pipeline/import/rosbag2/messages.h"
#include "pipeline/import/rosbag2/metadata.h"
#include "pipeline/import/rosbag2/rosbag2_import.h"
#include "pipeline/io/flight.h"
#include "pipeline/io/image_io.h"

namespace semexp::import {
namespace {

// ---- CDR serializer (test-only, written from the format, not from the reader) ----------------

class Cdr {
 public:
  explicit Cdr(bool big_endian) : big_(big_endian) {
    out_ = {0x00, static_cast<char>(big_endian ? 0x00 : 0x01), 0x00, 0x00};
  }
  template <typename T>
  Cdr& Put(T value) {
    while ((out_.size() - 4) % sizeof(T) != 0) out_.push_back('\0');
    char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    if (big_) std::reverse(bytes, bytes + sizeof(T));  // the host is little-endian
    out_.append(bytes, sizeof(T));
    return *this;
  }
  Cdr& U8(uint8_t v) { return Put(v); }
  Cdr& U32(uint32_t v) { return Put(v); }
  Cdr& I32(int32_t v) { return Put(v); }
  Cdr& F64(double v) { return Put(v); }
  Cdr& Str(const std::string& s) {
    U32(static_cast<uint32_t>(s.size() + 1));
    out_ += s;
    out_ += '\0';
    return *this;
  }
  Cdr& Raw(const std::string& bytes) {
    out_ += bytes;
    return *this;
  }
  Cdr& Header(int64_t stamp_ns, const std::string& frame) {
    return I32(static_cast<int32_t>(stamp_ns / 1000000000))
        .U32(static_cast<uint32_t>(stamp_ns % 1000000000))
        .Str(frame);
  }
  std::string bytes() const { return out_; }

 private:
  bool big_;
  std::string out_;
};

constexpr int64_t kSec = 1000000000;
constexpr int kW = 8, kH = 6;

std::string ImageBytes(bool big, int64_t stamp, const std::string& encoding, uint32_t step,
                       const std::string& data) {
  return Cdr(big)
      .Header(stamp, "camera_optical")
      .U32(kH)
      .U32(kW)
      .Str(encoding)
      .U8(big ? 1 : 0)
      .U32(step)
      .U32(static_cast<uint32_t>(data.size()))
      .Raw(data)
      .bytes();
}

// rgb8 (or bgr8: channels swapped) pixel (x, y) = (10x, 20y, 7).
std::string ColourImage(bool big, int64_t stamp, const std::string& encoding) {
  std::string data;
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const char rgb[3] = {static_cast<char>(10 * x), static_cast<char>(20 * y), 7};
      if (encoding == "bgr8") {
        data += {rgb[2], rgb[1], rgb[0]};
      } else {
        data.append(rgb, 3);
      }
    }
  }
  return ImageBytes(big, stamp, encoding, 3 * kW, data);
}

// 16UC1 millimetres 1000 + x + 10y (+ k so frames differ).
std::string DepthImage16(bool big, int64_t stamp, int k) {
  std::string data;
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const uint16_t v = static_cast<uint16_t>(1000 + x + 10 * y + k);
      const char b[2] = {static_cast<char>(v & 0xff), static_cast<char>(v >> 8)};
      data += big ? std::string{b[1], b[0]} : std::string{b[0], b[1]};
    }
  }
  return ImageBytes(big, stamp, "16UC1", 2 * kW, data);
}

// 32FC1 metres 1.5 + 0.25x (exact in binary); (0, 0) NaN, (1, 0) +inf.
std::string DepthImage32(bool big, int64_t stamp) {
  std::string data;
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      float v = 1.5f + 0.25f * static_cast<float>(x);
      if (y == 0 && x == 0) v = std::numeric_limits<float>::quiet_NaN();
      if (y == 0 && x == 1) v = std::numeric_limits<float>::infinity();
      char b[4];
      std::memcpy(b, &v, 4);
      if (big) std::reverse(b, b + 4);
      data.append(b, 4);
    }
  }
  return ImageBytes(big, stamp, "32FC1", 4 * kW, data);
}

std::string CameraInfo(bool big, int64_t stamp) {
  Cdr c(big);
  c.Header(stamp, "camera_optical").U32(kH).U32(kW).Str("plumb_bob");
  c.U32(5);
  for (int i = 0; i < 5; ++i) c.F64(0);
  const double k[9] = {10, 0, 3.5, 0, 11, 2.5, 0, 0, 1};
  for (double v : k) c.F64(v);
  for (int i = 0; i < 9; ++i) c.F64(i % 4 == 0 ? 1 : 0);
  for (int i = 0; i < 12; ++i) c.F64(0);
  c.U32(0).U32(0);                      // binning
  c.U32(0).U32(0).U32(0).U32(0).U8(0);  // roi
  return c.bytes();
}

struct Pose {
  double x, y, z, qx, qy, qz, qw;
};

Pose YawPose(double x, double y, double z, double yaw) {
  return {x, y, z, 0, 0, std::sin(yaw / 2), std::cos(yaw / 2)};
}

std::string PoseStamped(bool big, int64_t stamp, const Pose& p) {
  return Cdr(big)
      .Header(stamp, "world")
      .F64(p.x)
      .F64(p.y)
      .F64(p.z)
      .F64(p.qx)
      .F64(p.qy)
      .F64(p.qz)
      .F64(p.qw)
      .bytes();
}

struct Tf {
  int64_t stamp;
  std::string parent, child;
  Pose pose;
};

std::string TfMessage(bool big, const std::vector<Tf>& tfs) {
  Cdr c(big);
  c.U32(static_cast<uint32_t>(tfs.size()));
  for (const Tf& t : tfs) {
    c.Header(t.stamp, t.parent).Str(t.child);
    c.F64(t.pose.x).F64(t.pose.y).F64(t.pose.z);
    c.F64(t.pose.qx).F64(t.pose.qy).F64(t.pose.qz).F64(t.pose.qw);
  }
  return c.bytes();
}

// ---- bag contents and writers ---------------------------------------------------------------

struct Topic {
  std::string name, type;
};
struct Msg {
  int topic;  // index into BagSpec::topics
  int64_t log_time;
  std::string data;
};
struct BagSpec {
  std::vector<Topic> topics;
  std::vector<Msg> messages;
};

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

void WriteMetadata(const fs::path& dir, const BagSpec& bag, const std::string& storage,
                   const std::string& file, const std::string& compression_mode = "") {
  std::string y = "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: " + storage +
                  "\n  relative_file_paths:\n    - " + file + "\n  compression_format: '" +
                  (compression_mode.empty() ? "" : "zstd") + "'\n  compression_mode: '" +
                  compression_mode + "'\n  topics_with_message_count:\n";
  for (const Topic& t : bag.topics) {
    y += "    - topic_metadata:\n        name: " + t.name + "\n        type: " + t.type +
         "\n        serialization_format: cdr\n        offered_qos_profiles: ''\n"
         "      message_count: 1\n";
  }
  WriteText(dir / "metadata.yaml", y);
}

void Sql(sqlite3* db, const std::string& sql) {
  char* err = nullptr;
  ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err), SQLITE_OK) << err;
}

// A rosbag2 .db3; `legacy` drops offered_qos_profiles as the oldest bags do.
void WriteDb3(const fs::path& path, const BagSpec& bag, bool legacy = false) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  Sql(db, std::string("CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT "
                      "NOT NULL, serialization_format TEXT NOT NULL") +
              (legacy ? ")" : ", offered_qos_profiles TEXT NOT NULL)"));
  Sql(db,
      "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp "
      "INTEGER NOT NULL, data BLOB NOT NULL)");
  for (size_t i = 0; i < bag.topics.size(); ++i) {
    Sql(db, "INSERT INTO topics VALUES(" + std::to_string(i + 1) + ", '" + bag.topics[i].name +
                "', '" + bag.topics[i].type + "', 'cdr'" + (legacy ? ")" : ", '')"));
  }
  sqlite3_stmt* stmt = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "INSERT INTO messages(topic_id, timestamp, data) VALUES(?,?,?)",
                               -1, &stmt, nullptr),
            SQLITE_OK);
  for (const Msg& m : bag.messages) {
    sqlite3_bind_int(stmt, 1, m.topic + 1);
    sqlite3_bind_int64(stmt, 2, m.log_time);
    sqlite3_bind_blob(stmt, 3, m.data.data(), static_cast<int>(m.data.size()), SQLITE_TRANSIENT);
    ASSERT_EQ(sqlite3_step(stmt), SQLITE_DONE);
    sqlite3_reset(stmt);
  }
  sqlite3_finalize(stmt);
  sqlite3_close(db);
}

// MCAP little-endian primitives.
template <typename T>
void Le(std::string& out, T v) {
  for (size_t i = 0; i < sizeof(T); ++i) out += static_cast<char>((uint64_t(v) >> (8 * i)) & 0xff);
}
void LeStr(std::string& out, const std::string& s) {
  Le<uint32_t>(out, static_cast<uint32_t>(s.size()));
  out += s;
}
void Record(std::string& out, uint8_t op, const std::string& content) {
  out += static_cast<char>(op);
  Le<uint64_t>(out, content.size());
  out += content;
}

// kHugeUncompressedSize: compressed chunks claim 8 GiB of records (tests/fuzz found a reader
// that allocated whatever a chunk claimed).
enum class Corrupt { kNone, kBadCompressedBytes, kHugeUncompressedSize };
constexpr uint64_t kHugeSize = uint64_t{1} << 33;

// An MCAP file: schemas and channels up front, then `per_chunk` messages per chunk, chunk i
// compressed with compressions[i % size], then DataEnd, Footer, magic.
std::string McapBytes(const BagSpec& bag, const std::vector<std::string>& compressions,
                      size_t per_chunk, Corrupt corrupt = Corrupt::kNone) {
  const std::string magic = "\x89MCAP0\r\n";
  std::string out = magic;
  std::string c;
  LeStr(c, "ros2");
  LeStr(c, "semexp test writer");
  Record(out, 0x01, c);
  for (size_t i = 0; i < bag.topics.size(); ++i) {
    c.clear();
    Le<uint16_t>(c, static_cast<uint16_t>(i + 1));
    LeStr(c, bag.topics[i].type);
    LeStr(c, "ros2msg");
    LeStr(c, "");  // definition text is not needed by the reader
    Record(out, 0x03, c);
    c.clear();
    Le<uint16_t>(c, static_cast<uint16_t>(i));
    Le<uint16_t>(c, static_cast<uint16_t>(i + 1));
    LeStr(c, bag.topics[i].name);
    LeStr(c, "cdr");
    Le<uint32_t>(c, 0);  // empty metadata map
    Record(out, 0x04, c);
  }
  for (size_t start = 0, chunk = 0; start < bag.messages.size(); start += per_chunk, ++chunk) {
    std::string records;
    int64_t t0 = bag.messages[start].log_time, t1 = t0;
    for (size_t i = start; i < std::min(bag.messages.size(), start + per_chunk); ++i) {
      const Msg& m = bag.messages[i];
      c.clear();
      Le<uint16_t>(c, static_cast<uint16_t>(m.topic));
      Le<uint32_t>(c, static_cast<uint32_t>(i));
      Le<uint64_t>(c, m.log_time);
      Le<uint64_t>(c, m.log_time);
      c += m.data;
      Record(records, 0x05, c);
      t1 = m.log_time;
    }
    const std::string& compression = compressions[chunk % compressions.size()];
    std::string packed;
    if (compression == "zstd") {
      packed.resize(ZSTD_compressBound(records.size()));
      packed.resize(ZSTD_compress(packed.data(), packed.size(), records.data(), records.size(), 3));
    } else if (compression == "lz4") {
      packed.resize(LZ4F_compressFrameBound(records.size(), nullptr));
      packed.resize(LZ4F_compressFrame(packed.data(), packed.size(), records.data(), records.size(),
                                       nullptr));
    } else {
      packed = records;
    }
    if (corrupt == Corrupt::kBadCompressedBytes && !compression.empty()) {
      for (size_t i = packed.size() / 3; i < packed.size(); ++i) packed[i] ^= 0x5a;
    }
    c.clear();
    Le<uint64_t>(c, t0);
    Le<uint64_t>(c, t1);
    const bool huge = corrupt == Corrupt::kHugeUncompressedSize && !compression.empty();
    Le<uint64_t>(c, huge ? kHugeSize : records.size());
    Le<uint32_t>(c, static_cast<uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(records.data()),
                                                static_cast<uInt>(records.size()))));
    LeStr(c, compression);
    Le<uint64_t>(c, packed.size());
    c += packed;
    Record(out, 0x06, c);
  }
  c.clear();
  Le<uint32_t>(c, 0);
  Record(out, 0x0F, c);  // DataEnd
  c.clear();
  Le<uint64_t>(c, 0);
  Le<uint64_t>(c, 0);
  Le<uint32_t>(c, 0);
  Record(out, 0x02, c);  // Footer
  return out + magic;
}

// ---- the scene ------------------------------------------------------------------------------

constexpr int64_t kT0 = 100 * kSec;
constexpr int kFrames = 4;

int64_t DepthStamp(int k) { return kT0 + (k * 100 + 50) * 1000000; }  // 100.05, 100.15, ...

enum class PoseSource { kPoseStamped, kTf };

// rgb (5 ms before depth) + depth + camera info + poses every 0.2 s from 100.0 s, or TF: static
// map→odom and dynamic odom→camera_optical. One extra rgb without a depth partner.
BagSpec Scene(const std::string& colour, const std::string& depth, PoseSource poses, bool big) {
  BagSpec bag;
  bag.topics = {{"/cam/color", "sensor_msgs/msg/Image"},
                {"/cam/depth", "sensor_msgs/msg/Image"},
                {"/cam/info", "sensor_msgs/msg/CameraInfo"}};
  if (poses == PoseSource::kPoseStamped) {
    bag.topics.push_back({"/cam/pose", "geometry_msgs/msg/PoseStamped"});
  } else {
    bag.topics.push_back({"/tf", "tf2_msgs/msg/TFMessage"});
    bag.topics.push_back({"/tf_static", "tf2_msgs/msg/TFMessage"});
    bag.messages.push_back(
        {4, kT0, TfMessage(big, {{kT0, "map", "odom", YawPose(1, 2, 3, std::numbers::pi / 2)}})});
  }
  bag.messages.push_back({2, kT0, CameraInfo(big, kT0)});
  for (int i = 0; i <= kFrames; ++i) {
    const int64_t t = kT0 + i * 200000000;
    // Position (2i, 0, 0), yaw i·90°: the frames half-way between get (2i+1, 0, 0), yaw +45°.
    const Pose p = YawPose(2.0 * i, 0, 0, i * std::numbers::pi / 2);
    if (poses == PoseSource::kPoseStamped) {
      bag.messages.push_back({3, t, PoseStamped(big, t, p)});
    } else {
      bag.messages.push_back({3, t, TfMessage(big, {{t, "/odom", "camera_optical", p}})});
    }
  }
  for (int k = 0; k < kFrames; ++k) {
    const int64_t td = DepthStamp(2 * k);  // 100.05, 100.25, ...: between two pose samples
    bag.messages.push_back({0, td - 5000000, ColourImage(big, td - 5000000, colour)});
    bag.messages.push_back(
        {1, td, depth == "16UC1" ? DepthImage16(big, td, k) : DepthImage32(big, td)});
  }
  bag.messages.push_back({0, kT0 + 2 * kSec, ColourImage(big, kT0 + 2 * kSec, colour)});
  std::stable_sort(bag.messages.begin(), bag.messages.end(),
                   [](const Msg& a, const Msg& b) { return a.log_time < b.log_time; });
  return bag;
}

// The expected T_W_C of frame k (depth stamp 100.05 + 0.2k): a quarter of the way between pose
// samples k and k+1, by hand: position 2k + 0.5, yaw (k + 0.25)·90°.
Transform ExpectedPose(int k, PoseSource poses) {
  const double yaw = (k + 0.25) * std::numbers::pi / 2;
  Transform T = Transform::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(2.0 * k + 0.5, 0, 0);
  if (poses == PoseSource::kTf) {
    // map→odom: (1, 2, 3), yaw 90°: p_map = (1 - y, 2 + x, 3) and yaw + 90°.
    Transform T_map_odom = Transform::Identity();
    T_map_odom.linear() =
        Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T_map_odom.translation() = Eigen::Vector3d(1, 2, 3);
    T = T_map_odom * T;
  }
  return T;
}

// ---- fixture --------------------------------------------------------------------------------

class Rosbag2Test : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) /
           ("semexp_rosbag2_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "bag");
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  fs::path Bag() const { return dir_ / "bag"; }
  fs::path Run() const { return dir_ / "run"; }

  void WriteDb3Bag(const BagSpec& bag, bool legacy = false) {
    WriteDb3(Bag() / "bag_0.db3", bag, legacy);
    WriteMetadata(Bag(), bag, "sqlite3", "bag_0.db3");
  }
  void WriteMcapBag(const BagSpec& bag, const std::vector<std::string>& compressions,
                    Corrupt corrupt = Corrupt::kNone) {
    WriteText(Bag() / "bag_0.mcap", McapBytes(bag, compressions, 3, corrupt));
    WriteMetadata(Bag(), bag, "mcap", "bag_0.mcap");
  }

  io::Flight Import(Rosbag2Options options) {
    if (options.bag.empty()) options.bag = Bag().string();
    options.Check();
    fs::create_directories(Run());
    db::Database db = db::Database::Open(Run() / "run.db");
    db::StageRun run(db, Run(), {"import", "test", "semexp-import rosbag2", "{}"});
    app::StageContext ctx;
    ctx.run_dir = Run();
    ctx.db = &db;
    ctx.run = &run;
    ctx.quiet = true;
    ImportRosbag2(options, ctx);
    run.Finish();
    return io::ReadFlight(Run() / "flight");
  }

  // The one-line error of a failing import (empty when it succeeds).
  std::string ImportError(const Rosbag2Options& options) {
    try {
      Import(options);
    } catch (const Error& e) {
      EXPECT_FALSE(fs::exists(Run() / "flight")) << "partial flight left behind";
      return e.what();
    }
    return "";
  }

  fs::path dir_;
};

void ExpectPose(const Transform& actual, const Transform& expected) {
  EXPECT_TRUE(actual.translation().isApprox(expected.translation(), 1e-9))
      << actual.translation().transpose() << " vs " << expected.translation().transpose();
  EXPECT_TRUE(actual.linear().isApprox(expected.linear(), 1e-9)) << actual.linear() << "\nvs\n"
                                                                 << expected.linear();
}

void CheckFlight(const io::Flight& flight, PoseSource poses, const std::string& depth) {
  EXPECT_EQ(flight.camera.width, kW);
  EXPECT_EQ(flight.camera.height, kH);
  EXPECT_EQ(flight.camera.fx, 10);
  EXPECT_EQ(flight.camera.fy, 11);
  EXPECT_EQ(flight.camera.cx, 3.5);
  EXPECT_EQ(flight.camera.cy, 2.5);
  EXPECT_EQ(flight.camera.depth_scale, 1000);
  ASSERT_EQ(flight.frames.size(), static_cast<size_t>(kFrames));
  for (int k = 0; k < kFrames; ++k) {
    const int64_t t = DepthStamp(2 * k);
    char stamp[32];
    std::snprintf(stamp, sizeof(stamp), "%lld.%09lld", static_cast<long long>(t / kSec),
                  static_cast<long long>(t % kSec));
    EXPECT_EQ(flight.frames[k].timestamp, stamp);
    ExpectPose(flight.frames[k].T_W_C, ExpectedPose(k, poses));
    const ImageU8 rgb = io::LoadRgb(flight, k);
    EXPECT_EQ(rgb.at(3, 2, 0), 30);
    EXPECT_EQ(rgb.at(3, 2, 1), 40);
    EXPECT_EQ(rgb.at(3, 2, 2), 7);
    const ImageU16 d = io::LoadDepth(flight, k);
    if (depth == "16UC1") {
      EXPECT_EQ(d.at(3, 2), 1000 + 3 + 20 + k);
      EXPECT_EQ(d.at(7, 5), 1000 + 7 + 50 + k);
    } else {
      EXPECT_EQ(d.at(0, 0), 0);  // NaN
      EXPECT_EQ(d.at(1, 0), 0);  // inf
      EXPECT_EQ(d.at(3, 2), 1500 + 750);
      EXPECT_EQ(d.at(7, 5), 1500 + 7 * 250);
    }
  }
}

// ---- round trips ----------------------------------------------------------------------------

TEST_F(Rosbag2Test, Db3Rgb8Depth16PoseStamped) {
  WriteDb3Bag(Scene("rgb8", "16UC1", PoseSource::kPoseStamped, false));
  CheckFlight(Import({}), PoseSource::kPoseStamped, "16UC1");
  // Frames and the bag files are recorded.
  db::Database db = db::Database::Open(Run() / "run.db");
  db::Statement frames = db.Prepare("SELECT count(*) FROM frames");
  ASSERT_TRUE(frames.Step());
  EXPECT_EQ(frames.Int64(0), kFrames);
  db::Statement inputs =
      db.Prepare("SELECT count(*) FROM artifacts WHERE role = 'in' AND path LIKE '%bag_0.db3'");
  ASSERT_TRUE(inputs.Step());
  EXPECT_EQ(inputs.Int64(0), 1);
}

TEST_F(Rosbag2Test, Db3BigEndianLegacyTopicsTableExplicitTopics) {
  WriteDb3Bag(Scene("bgr8", "16UC1", PoseSource::kPoseStamped, true), /*legacy=*/true);
  Rosbag2Options options;
  options.rgb_topic = "/cam/color";
  options.depth_topic = "/cam/depth";
  options.info_topic = "/cam/info";
  options.pose_topic = "/cam/pose";
  CheckFlight(Import(options), PoseSource::kPoseStamped, "16UC1");
}

TEST_F(Rosbag2Test, SingleDb3FileWithoutMetadata) {
  WriteDb3(dir_ / "alone.db3", Scene("rgb8", "16UC1", PoseSource::kPoseStamped, false));
  Rosbag2Options options;
  options.bag = (dir_ / "alone.db3").string();
  CheckFlight(Import(options), PoseSource::kPoseStamped, "16UC1");
}

TEST_F(Rosbag2Test, McapUncompressedLz4ZstdChunksTfChain) {
  WriteMcapBag(Scene("bgr8", "32FC1", PoseSource::kTf, false), {"", "lz4", "zstd"});
  Rosbag2Options options;
  options.tf_parent = "map";
  options.tf_child = "camera_optical";
  CheckFlight(Import(options), PoseSource::kTf, "32FC1");
}

TEST_F(Rosbag2Test, McapBigEndianPoseStamped) {
  WriteMcapBag(Scene("rgb8", "16UC1", PoseSource::kPoseStamped, true), {"zstd"});
  CheckFlight(Import({}), PoseSource::kPoseStamped, "16UC1");
}

TEST_F(Rosbag2Test, TfLookupBetweenSiblingFrames) {
  // odom → camera_optical queried as camera_optical's pose in odom and the inverse chain.
  WriteMcapBag(Scene("rgb8", "16UC1", PoseSource::kTf, false), {"lz4"});
  Rosbag2Options options;
  options.tf_parent = "odom";
  options.tf_child = "/camera_optical";
  const io::Flight flight = Import(options);
  ASSERT_EQ(flight.frames.size(), static_cast<size_t>(kFrames));
  ExpectPose(flight.frames[1].T_W_C, ExpectedPose(1, PoseSource::kPoseStamped));
}

TEST_F(Rosbag2Test, FramesOutsideThePosesAreDropped) {
  BagSpec bag = Scene("rgb8", "16UC1", PoseSource::kPoseStamped, false);
  // A depth + rgb pair at 101.5 s, after the last pose (100.8 s).
  const int64_t t = kT0 + 1500000000;
  bag.messages.push_back({0, t, ColourImage(false, t, "rgb8")});
  bag.messages.push_back({1, t, DepthImage16(false, t, 0)});
  WriteDb3Bag(bag);
  EXPECT_EQ(Import({}).frames.size(), static_cast<size_t>(kFrames));
}

// ---- bad input ------------------------------------------------------------------------------

TEST_F(Rosbag2Test, MissingTopicListsTheBagsTopics) {
  WriteDb3Bag(Scene("rgb8", "16UC1", PoseSource::kPoseStamped, false));
  Rosbag2Options options;
  options.rgb_topic = "/nope";
  const std::string e = ImportError(options);
  EXPECT_NE(e.find("--rgb-topic"), std::string::npos) << e;
  EXPECT_NE(e.find("no topic '/nope'"), std::string::npos) << e;
  EXPECT_NE(e.find("/cam/depth (sensor_msgs/msg/Image)"), std::string::npos) << e;
}

TEST_F(Rosbag2Test, UnsupportedEncoding) {
  BagSpec bag = Scene("rgb8", "16UC1", PoseSource::kPoseStamped, false);
  for (Msg& m : bag.messages) {
    if (m.topic == 0)
      m.data = ImageBytes(false, m.log_time, "yuv422", 2 * kW, std::string(2 * kW * kH, 'x'));
  }
  WriteDb3Bag(bag);
  const std::string e = ImportError({});
  EXPECT_NE(e.find("yuv422"), std::string::npos) << e;
  Rosbag2Options options;
  options.rgb_topic = "/cam/color";
  const std::string given = ImportError(options);
  EXPECT_NE(given.find("encoding yuv422; unsupported"), std::string::npos) << given;
}

TEST_F(Rosbag2Test, TruncatedMessageNamesFileTopicAndIndex) {
  BagSpec bag = Scene("rgb8", "16UC1", PoseSource::kPoseStamped, false);
  int seen = 0;
  for (Msg& m : bag.messages) {
    if (m.topic == 1 && seen++ == 2) m.data.resize(m.data.size() - 10);
  }
  WriteDb3Bag(bag);
  const std::string e = ImportError({});
  EXPECT_NE(e.find("bag_0.db3: /cam/depth message 2"), std::string::npos) << e;
}

TEST_F(Rosbag2Test, TruncatedDb3) {
  WriteDb3Bag(Scene("rgb8", "16UC1", PoseSource::kPoseStamped, false));
  const fs::path file = Bag() / "bag_0.db3";
  fs::resize_file(file, fs::file_size(file) / 2);
  const std::string e = ImportError({});
  EXPECT_NE(e.find("bag_0.db3"), std::string::npos) << e;
  EXPECT_NE(e.find("SQLite"), std::string::npos) << e;
}

TEST_F(Rosbag2Test, TruncatedMcap) {
  WriteMcapBag(Scene("rgb8", "16UC1", PoseSource::kPoseStamped, false), {""});
  const fs::path file = Bag() / "bag_0.mcap";
  fs::resize_file(file, fs::file_size(file) - 100);
  const std::string e = ImportError({});
  EXPECT_NE(e.find("bag_0.mcap"), std::string::npos) << e;
  EXPECT_NE(e.find("truncated MCAP"), std::string::npos) << e;
}

TEST_F(Rosbag2Test, ZstdChunkThatDoesNotDecompress) {
  WriteMcapBag(Scene("rgb8", "16UC1", PoseSource::kPoseStamped, false), {"zstd"},
               Corrupt::kBadCompressedBytes);
  const std::string e = ImportError({});
  EXPECT_NE(e.find("zstd chunk does not decompress"), std::string::npos) << e;
}

TEST_F(Rosbag2Test, Lz4ChunkThatDoesNotDecompress) {
  WriteMcapBag(Scene("rgb8", "16UC1", PoseSource::kPoseStamped, false), {"lz4"},
               Corrupt::kBadCompressedBytes);
  const std::string e = ImportError({});
  EXPECT_NE(e.find("lz4"), std::string::npos) << e;
  EXPECT_NE(e.find("bag_0.mcap"), std::string::npos) << e;
}

// This process's peak resident memory so far, in MiB.
long PeakRssMib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024;  // KiB on Linux
}

// Before the fix these allocated (and zeroed) the claimed 8 GiB up front; now the buffer grows
// with what the chunk really holds and the size mismatch is the error.
TEST_F(Rosbag2Test, ZstdChunkClaimingGigabytes) {
  WriteMcapBag(Scene("rgb8", "16UC1", PoseSource::kPoseStamped, false), {"zstd"},
               Corrupt::kHugeUncompressedSize);
  const std::string e = ImportError({});
  EXPECT_NE(e.find("bag_0.mcap: record 0x06 at offset "), std::string::npos) << e;
  EXPECT_NE(e.find(" uncompressed_size: is 8589934592, zstd gave "), std::string::npos) << e;
  EXPECT_LT(PeakRssMib(), 1024);
}

TEST_F(Rosbag2Test, Lz4ChunkClaimingGigabytes) {
  WriteMcapBag(Scene("rgb8", "16UC1", PoseSource::kPoseStamped, false), {"lz4"},
               Corrupt::kHugeUncompressedSize);
  const std::string e = ImportError({});
  EXPECT_NE(e.find(" uncompressed_size: is 8589934592, lz4 gave "), std::string::npos) << e;
  EXPECT_LT(PeakRssMib(), 1024);
}

// Inputs tests/fuzz found (tests/fuzz/regressions/mcap/): each must be a plain Error.
TEST(Rosbag2FuzzRegressions, McapFindingsAreErrors) {
  const fs::path dir = fs::path(SEMEXP_SOURCE_DIR) / "tests/fuzz/regressions/mcap";
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    ++files;
    EXPECT_THROW(rosbag2::ReadMcap(entry.path(), [](const rosbag2::TopicInfo&, int64_t,
                                                    std::span<const uint8_t>) {}),
                 Error)
        << entry.path();
  }
  EXPECT_GE(files, 1);
}

// tests/fuzz: yaml-cpp's BadSubscript (operator[] on a scalar) escaped ReadBagMetadata.
TEST(Rosbag2FuzzRegressions, MetadataOfTheWrongShapeIsAnError) {
  const fs::path path =
      fs::path(::testing::TempDir()) / ("semexp_metadata_" + std::to_string(::getpid()) + ".yaml");
  auto error_of = [&](const std::string& yaml) -> std::string {
    WriteText(path, yaml);
    try {
      rosbag2::ReadBagMetadata(path);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  const std::string head =
      "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n";
  EXPECT_EQ(
      error_of(head + "  topics_with_message_count:\n    - not a mapping\n"
                      "  relative_file_paths: [bag_0.db3]\n"),
      path.string() + ": topics_with_message_count[0]: expected a mapping with 'topic_metadata'");
  EXPECT_EQ(error_of(head + "  files:\n    - bag_0.db3\n"),
            path.string() + ": files[0]: expected a mapping with 'path'");
  EXPECT_EQ(error_of("just a scalar\n"),
            path.string() + ": rosbag2_bagfile_information: missing; not a rosbag2 metadata.yaml");
  const fs::path found = fs::path(SEMEXP_SOURCE_DIR) /
                         "tests/fuzz/regressions/rosbag2_metadata/crash-topic-entry-scalar.yaml";
  EXPECT_THROW(rosbag2::ReadBagMetadata(found), Error);
  fs::remove(path);
}

TEST_F(Rosbag2Test, FileCompressionRefused) {
  const BagSpec bag = Scene("rgb8", "16UC1", PoseSource::kPoseStamped, false);
  WriteDb3(Bag() / "bag_0.db3", bag);
  WriteMetadata(Bag(), bag, "sqlite3", "bag_0.db3", "FILE");
  const std::string e = ImportError({});
  EXPECT_NE(e.find("metadata.yaml: compression_mode: compressed bags (FILE, zstd)"),
            std::string::npos)
      << e;
}

TEST_F(Rosbag2Test, TfFrameMissing) {
  WriteMcapBag(Scene("rgb8", "16UC1", PoseSource::kTf, false), {""});
  Rosbag2Options options;
  options.tf_parent = "map";
  options.tf_child = "camera_link";
  const std::string e = ImportError(options);
  EXPECT_NE(e.find("no TF frame 'camera_link'"), std::string::npos) << e;
  EXPECT_NE(e.find("odom -> camera_optical (5 samples)"), std::string::npos) << e;
}

TEST(Rosbag2OptionsTest, Check) {
  Rosbag2Options options;
  EXPECT_THROW(options.Check(), UsageError);
  options.bag = "x";
  options.Check();
  options.tf_parent = "map";
  EXPECT_THROW(options.Check(), UsageError);
  options.tf_child = "cam";
  options.Check();
  options.pose_topic = "/p";
  EXPECT_THROW(options.Check(), UsageError);
}

}  // namespace
}  // namespace semexp::import
