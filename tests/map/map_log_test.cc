// The map-state log: the map after every frame rebuilt from the file, node for node; the format
// as schemas/map_log.md spells it; every corruption an Error naming the file and the frame.
#include "pipeline/io/map_log.h"

#include <gtest/gtest.h>
#include <zstd.h>

#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "pipeline/core/error.h"
#include "tests/map/replay_scenes.h"
#include "tests/support/temp_dir.h"

namespace semexp::io {
namespace {

using map::Fusion;
using map::NodeChange;
using semexp::testing::TempDir;
namespace rt = map::replay_test;

std::string Timestamp(size_t f) { return "1700000000." + std::to_string(100 + f); }

// Integrates `frames` and logs them; returns each block's end offset in the file (block f spans
// [ends[f - 1], ends[f]), the header ends at ends[-1] = header size).
struct Written {
  size_t header_end = 0;
  std::vector<size_t> block_ends;
  size_t file_size = 0;
  uint64_t entries = 0, raw = 0, compressed = 0;
};

Written WriteLog(const fs::path& path, const map::IntegratorOptions& options,
                 const std::vector<cloud::AnnotatedCloud>& frames,
                 int level = MapLogWriter::kDefaultLevel) {
  map::SemanticOcTree tree(options.resolution);
  map::Integrator integrator(tree, options);
  MapLogWriter writer(path, MapLogHeader::From(options), level);
  Written w;
  w.header_end = writer.file_bytes();
  for (size_t f = 0; f < frames.size(); ++f) {
    std::vector<NodeChange> changes;
    integrator.Integrate(frames[f], nullptr, &changes);
    writer.Write(static_cast<uint32_t>(f + 10), Timestamp(f), static_cast<int32_t>(f / 2) - 1,
                 changes);
    w.block_ends.push_back(writer.file_bytes());
  }
  writer.Finish();
  w.file_size = writer.file_bytes();
  w.entries = writer.entries();
  w.raw = writer.raw_bytes();
  w.compressed = writer.compressed_bytes();
  EXPECT_EQ(fs::file_size(path), w.file_size);
  return w;
}

void ExpectSameChange(const NodeChange& got, const NodeChange& want, const std::string& where) {
  ASSERT_EQ(got.kind, want.kind) << where;
  ASSERT_EQ(got.key, want.key) << where;
  ASSERT_EQ(got.depth, want.depth) << where;
  ASSERT_EQ(got.log_odds, want.log_odds) << where;
  ASSERT_EQ(got.label, want.label) << where;
  ASSERT_EQ(got.visits, want.visits) << where;
  ASSERT_EQ(got.confidence, want.confidence) << where;
  ASSERT_EQ(got.has_topk, want.has_topk) << where;
  ASSERT_EQ(got.topk, want.topk) << where;
}

// Writes the log, then integrates the frames again in step with MapStates reading it: after
// every frame the two trees are equal node for node and the entries read are those integrated.
void ExpectFileReplayEqual(Fusion fusion, double resolution,
                           const std::vector<cloud::AnnotatedCloud>& frames) {
  TempDir dir;
  const fs::path path = dir / "changes.log";
  const map::IntegratorOptions options = rt::Options(fusion, resolution);
  WriteLog(path, options, frames);

  map::SemanticOcTree fused(options.resolution);
  map::Integrator integrator(fused, options);
  MapStates states(path);
  EXPECT_EQ(states.header(), MapLogHeader::From(options));
  EXPECT_EQ(states.tree().getResolution(), options.resolution);
  EXPECT_EQ(states.tree().getClampingThresMaxLog(), fused.getClampingThresMaxLog());
  EXPECT_EQ(states.tree().getProbMissLog(), fused.getProbMissLog());
  for (size_t f = 0; f < frames.size(); ++f) {
    std::vector<NodeChange> changes;
    integrator.Integrate(frames[f], nullptr, &changes);
    ASSERT_TRUE(states.Next()) << f;
    EXPECT_EQ(states.frame().index, f + 10);
    EXPECT_EQ(states.frame().timestamp, Timestamp(f));
    EXPECT_EQ(states.frame().iteration, static_cast<int32_t>(f / 2) - 1);
    ASSERT_EQ(states.changes().size(), changes.size()) << f;
    for (size_t i = 0; i < changes.size(); ++i) {
      ExpectSameChange(states.changes()[i], changes[i],
                       "frame " + std::to_string(f) + " entry " + std::to_string(i));
    }
    rt::ExpectSameTree(fused, states.tree(), "frame " + std::to_string(f));
    if (::testing::Test::HasFatalFailure()) return;
  }
  EXPECT_FALSE(states.Next());
  EXPECT_FALSE(states.Next());
}

class MapLogReplay : public ::testing::TestWithParam<Fusion> {};

TEST_P(MapLogReplay, BlockSceneFromTheFile) {
  ExpectFileReplayEqual(GetParam(), rt::kBlockResolution, rt::BlockFrames());
}

TEST_P(MapLogReplay, RandomSurfacesFromTheFile) {
  ExpectFileReplayEqual(GetParam(), 0.15, rt::RandomFrames(5));
}

INSTANTIATE_TEST_SUITE_P(Fusion, MapLogReplay, ::testing::Values(Fusion::kMax, Fusion::kBayes),
                         [](const ::testing::TestParamInfo<Fusion>& p) {
                           return std::string(p.param == Fusion::kMax ? "Max" : "Bayes");
                         });

TEST(MapLog, SameChangesGiveTheSameBytes) {
  TempDir dir;
  const auto options = rt::Options(Fusion::kBayes, 0.15);
  const auto frames = rt::RandomFrames(3);
  const Written a = WriteLog(dir / "a.log", options, frames);
  const Written b = WriteLog(dir / "b.log", options, frames);
  const std::string bytes = rt::Slurp(dir / "a.log");
  EXPECT_EQ(bytes.size(), a.file_size);
  EXPECT_EQ(rt::Slurp(dir / "b.log"), bytes);
  EXPECT_EQ(b.compressed, a.compressed);
  // Compression does something: the entries shrink at least 3x.
  EXPECT_GT(a.entries, 30000U);
  EXPECT_LT(a.compressed * 3, a.raw);
  // An empty log: header and end record.
  {
    MapLogWriter empty(dir / "empty.log", MapLogHeader::From(options));
    empty.Finish();
  }
  EXPECT_EQ(fs::file_size(dir / "empty.log"), 67U + 9U);
  MapStates states(dir / "empty.log");
  EXPECT_FALSE(states.Next());
  EXPECT_EQ(states.tree().size(), 0U);
}

// The error Next (or the constructor) throws when reading the whole file at `path`.
Error ReadError(const fs::path& path) {
  try {
    MapStates states(path);
    while (states.Next()) {
    }
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << path << " read without an error";
  return Error("", "", "");
}

void WriteBytes(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

class MapLogErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    good_ = dir_ / "changes.log";
    w_ = WriteLog(good_, rt::Options(Fusion::kBayes, rt::kBlockResolution), rt::BlockFrames());
    bytes_ = rt::Slurp(good_);
    ASSERT_EQ(w_.block_ends.size(), 19U);
  }
  size_t BlockBegin(size_t f) const { return f == 0 ? w_.header_end : w_.block_ends[f - 1]; }
  // Writes `bytes` to a new file and returns the error reading it.
  Error Read(const std::string& bytes) {
    bad_ = dir_ / ("bad" + std::to_string(files_++) + ".log");
    WriteBytes(bad_, bytes);
    return ReadError(bad_);
  }

  TempDir dir_;
  fs::path good_, bad_;
  Written w_;
  std::string bytes_;
  int files_ = 0;
};

TEST_F(MapLogErrors, TruncatedFileNamesTheFrame) {
  ASSERT_EQ(w_.header_end, 67U);
  // Inside the header.
  Error e = Read(bytes_.substr(0, 40));
  EXPECT_EQ(e.file(), bad_.string());
  EXPECT_EQ(e.field(), "header");
  EXPECT_NE(e.message().find("truncated"), std::string::npos) << e.what();
  // Inside frame f's block: its first byte, its metadata, its entries, its checksum.
  for (size_t f : {0U, 7U, 18U}) {
    const size_t begin = BlockBegin(f);
    const size_t end = w_.block_ends[f];
    for (size_t cut : {begin + 1, begin + 12, (begin + end) / 2, end - 1}) {
      e = Read(bytes_.substr(0, cut));
      EXPECT_EQ(e.file(), bad_.string());
      EXPECT_EQ(e.field(), "frame " + std::to_string(f)) << "cut at " << cut;
      EXPECT_NE(e.message().find("truncated"), std::string::npos) << e.what();
    }
  }
  // After the last frame block: no end record.
  e = Read(bytes_.substr(0, w_.block_ends.back()));
  EXPECT_EQ(e.field(), "frame 19");
  EXPECT_NE(e.message().find("missing end record"), std::string::npos) << e.what();
  // Inside the end record.
  e = Read(bytes_.substr(0, w_.file_size - 2));
  EXPECT_EQ(e.field(), "frame 19");
  EXPECT_NE(e.message().find("truncated"), std::string::npos) << e.what();
  // Bytes after the end record.
  e = Read(bytes_ + "x");
  EXPECT_EQ(e.field(), "frame 19");
}

TEST_F(MapLogErrors, FlippedByteIsAChecksumMismatchOfItsFrame) {
  for (size_t f : {0U, 5U, 13U, 18U}) {
    const size_t begin = BlockBegin(f);
    const size_t end = w_.block_ends[f];
    // The index, the timestamp, the middle of the entries, the checksum itself.
    for (size_t at : {begin + 2, begin + 12, (begin + end) / 2, end - 2}) {
      std::string bad = bytes_;
      bad[at] = static_cast<char>(bad[at] ^ 0x10);
      const Error e = Read(bad);
      EXPECT_EQ(e.file(), bad_.string());
      EXPECT_EQ(e.field(), "frame " + std::to_string(f)) << "byte " << at;
      EXPECT_NE(e.message().find("checksum mismatch"), std::string::npos) << e.what();
    }
  }
  // In the header's parameters and in the end record.
  std::string bad = bytes_;
  bad[30] = static_cast<char>(bad[30] ^ 0x01);
  Error e = Read(bad);
  EXPECT_EQ(e.field(), "header");
  EXPECT_NE(e.message().find("checksum mismatch"), std::string::npos) << e.what();
  bad = bytes_;
  bad[w_.file_size - 6] = static_cast<char>(bad[w_.file_size - 6] ^ 0x01);
  e = Read(bad);
  EXPECT_EQ(e.field(), "frame 19");
  EXPECT_NE(e.message().find("checksum mismatch"), std::string::npos) << e.what();
}

TEST_F(MapLogErrors, WrongMagicAndVersion) {
  std::string bad = bytes_;
  bad[0] = 'X';
  Error e = Read(bad);
  EXPECT_EQ(e.file(), bad_.string());
  EXPECT_EQ(e.field(), "header");
  EXPECT_NE(e.message().find("bad magic"), std::string::npos) << e.what();
  bad = bytes_;
  bad[8] = 2;  // format version 2
  e = Read(bad);
  EXPECT_EQ(e.field(), "header");
  EXPECT_NE(e.message().find("format version 2"), std::string::npos) << e.what();
  // A map.ot is not a log.
  e = Read("# Octomap OcTree file\nid SemanticOcTree\n");
  EXPECT_EQ(e.field(), "header");
}

TEST_F(MapLogErrors, ReaderStaysFailed) {
  std::string bad = bytes_;
  bad[BlockBegin(3) + 20] = static_cast<char>(bad[BlockBegin(3) + 20] ^ 0x01);
  WriteBytes(dir_ / "bad.log", bad);
  MapStates states(dir_ / "bad.log");
  for (int f = 0; f < 3; ++f) ASSERT_TRUE(states.Next());
  EXPECT_THROW(states.Next(), Error);
  try {
    states.Next();
    ADD_FAILURE() << "no error after an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.field(), "frame 3");
  }
}

// ---- The format as schemas/map_log.md spells it, built by hand --------------------------

void Le(std::string& s, uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void LeF32(std::string& s, float v) {
  uint32_t b = 0;
  std::memcpy(&b, &v, 4);
  Le(s, b, 4);
}
void LeF64(std::string& s, double v) {
  uint64_t b = 0;
  std::memcpy(&b, &v, 8);
  Le(s, b, 8);
}
uint32_t BitwiseCrc32(const std::string& s) {  // CRC-32/ISO-HDLC, one bit at a time
  uint32_t crc = 0xFFFFFFFF;
  for (char ch : s) {
    crc ^= static_cast<uint8_t>(ch);
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320U & (0U - (crc & 1U)));
  }
  return ~crc;
}
std::string HandHeader() {
  std::string h = "SEMXMLOG";
  Le(h, 1, 4);
  LeF64(h, 0.5);
  Le(h, 0, 1);  // max fusion
  for (double p : {0.7, 0.4, 0.12, 0.97, 0.5}) LeF64(h, p);
  Le(h, 150, 2);
  Le(h, BitwiseCrc32(h), 4);
  return h;
}
std::string HandFrame(uint32_t index, const std::string& raw, uint32_t n) {
  std::string packed(ZSTD_compressBound(raw.size()), '\0');
  packed.resize(ZSTD_compress(packed.data(), packed.size(), raw.data(), raw.size(), 3));
  std::string b = "F";
  Le(b, index, 4);
  Le(b, 7, 4);  // iteration
  Le(b, 3, 2);
  b += "t=1";
  Le(b, n, 4);
  Le(b, raw.size(), 4);
  Le(b, packed.size(), 4);
  b += packed;
  Le(b, BitwiseCrc32(b), 4);
  return b;
}
std::string HandEnd(uint32_t frames) {
  std::string e = "E";
  Le(e, frames, 4);
  Le(e, BitwiseCrc32(e), 4);
  return e;
}
// Two entries: kFree of voxel (32770, 32768, 32768) and kOccupied of (32770, 32768, 32769)
// (label 4, visits 1, confidence 0.5); `first_kind` replaces the first entry's kind.
std::string HandEntries(uint8_t first_kind) {
  std::string raw;
  Le(raw, first_kind, 1);
  Le(raw, 1, 1);
  Le(raw, 16, 1);  // depths
  Le(raw, 16, 1);
  Le(raw, 32770, 2);  // key x: the first, then the difference
  Le(raw, 0, 2);
  Le(raw, 32768, 2);  // y
  Le(raw, 0, 2);
  Le(raw, 32768, 2);  // z
  Le(raw, 1, 2);
  LeF32(raw, -0.4F);  // log-odds of both
  LeF32(raw, 0.85F);
  Le(raw, 4, 1);  // label, visits, confidence, has_topk of the kOccupied entry
  Le(raw, 1, 2);
  LeF32(raw, 0.5F);
  Le(raw, 0, 1);
  return raw;
}

// One kSemantics entry (label 2, visits 3, confidence 0.25) of voxel (1, 2, 3).
std::string HandSemanticsEntry() {
  std::string raw;
  Le(raw, 2, 1);
  Le(raw, 16, 1);
  Le(raw, 1, 2);
  Le(raw, 2, 2);
  Le(raw, 3, 2);
  Le(raw, 2, 1);
  Le(raw, 3, 2);
  LeF32(raw, 0.25F);
  Le(raw, 0, 1);
  return raw;
}

TEST_F(MapLogErrors, HandBuiltLogReadsAsDocumented) {
  WriteBytes(dir_ / "hand.log", HandHeader() + HandFrame(42, HandEntries(0), 2) + HandEnd(1));
  MapStates states(dir_ / "hand.log");
  EXPECT_EQ(states.header().resolution, 0.5);
  EXPECT_EQ(states.header().fusion, Fusion::kMax);
  EXPECT_EQ(states.header().clamp_max, 0.97);
  EXPECT_EQ(states.header().num_classes, 150);
  ASSERT_TRUE(states.Next());
  EXPECT_EQ(states.frame().index, 42U);
  EXPECT_EQ(states.frame().iteration, 7);
  EXPECT_EQ(states.frame().timestamp, "t=1");
  ASSERT_EQ(states.changes().size(), 2U);
  const NodeChange& occupied = states.changes()[1];
  EXPECT_EQ(occupied.kind, NodeChange::Kind::kOccupied);
  EXPECT_EQ(occupied.key, octomap::OcTreeKey(32770, 32768, 32769));
  EXPECT_EQ(occupied.label, 4);
  EXPECT_EQ(occupied.confidence, 0.5F);
  const auto* node = states.tree().search(octomap::OcTreeKey(32770, 32768, 32769));
  ASSERT_NE(node, nullptr);
  EXPECT_EQ(node->getLogOdds(), 0.85F);
  EXPECT_EQ(node->visits, 1);
  node = states.tree().search(octomap::OcTreeKey(32770, 32768, 32768));
  ASSERT_NE(node, nullptr);
  EXPECT_EQ(node->getLogOdds(), -0.4F);
  EXPECT_FALSE(states.Next());
}

TEST_F(MapLogErrors, UnknownKindAndBadEntries) {
  Error e = Read(HandHeader() + HandFrame(0, HandEntries(0), 2) + HandFrame(1, HandEntries(3), 2) +
                 HandEnd(2));
  EXPECT_EQ(e.file(), bad_.string());
  EXPECT_EQ(e.field(), "frame 1");
  EXPECT_NE(e.message().find("entry 0: unknown kind 3"), std::string::npos) << e.what();
  // A payload one byte longer than its kinds need.
  e = Read(HandHeader() + HandFrame(0, HandEntries(0) + "x", 2) + HandEnd(1));
  EXPECT_EQ(e.field(), "frame 0");
  // An end record counting another number of frames.
  e = Read(HandHeader() + HandFrame(0, HandEntries(0), 2) + HandEnd(2));
  EXPECT_EQ(e.field(), "frame 1");
  // Semantics of a key the map does not hold.
  e = Read(HandHeader() + HandFrame(0, HandEntries(0), 2) + HandFrame(1, HandSemanticsEntry(), 1) +
           HandEnd(2));
  EXPECT_EQ(e.file(), bad_.string());
  EXPECT_EQ(e.field(), "frame 1");
  EXPECT_NE(e.message().find("change 0"), std::string::npos) << e.what();
}

}  // namespace
}  // namespace semexp::io
