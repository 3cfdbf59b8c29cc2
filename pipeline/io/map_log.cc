#include "pipeline/io/map_log.h"

#include <zstd.h>

#include <array>
#include <cmath>
#include <cstring>
#include <limits>

#include "pipeline/core/error.h"

namespace semexp::io {
namespace {

using map::NodeChange;

constexpr std::array<char, 8> kMagic = {'S', 'E', 'M', 'X', 'M', 'L', 'O', 'G'};
constexpr size_t kHeaderSize = 67;  // schemas/map_log.md
constexpr char kFrameRecord = 'F';
constexpr char kEndRecord = 'E';
// Bytes per entry in the raw payload: kind, depth, key (3 x u16) for every entry; log-odds for
// kFree and kOccupied; label, visits, confidence, has_topk for kOccupied and kSemantics; the
// top-k (3 labels, 3 probabilities) when has_topk.
constexpr size_t kBaseBytes = 8;
constexpr size_t kLogOddsBytes = 4;
constexpr size_t kSemanticsBytes = 8;
constexpr size_t kTopKBytes = 15;
constexpr uint32_t kMaxEntries = 1U << 28;  // a frame touches at most ~(2 * 400)^3 / 8 voxels

// CRC-32 (IEEE 802.3, as zlib's crc32): reflected polynomial 0xEDB88320, initial and final
// value 0xFFFFFFFF.
uint32_t Crc32(const char* data, size_t size) {
  static const std::array<uint32_t, 256> kTable = [] {
    std::array<uint32_t, 256> table{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1U) != 0 ? 0xEDB88320U ^ (c >> 1) : c >> 1;
      table[i] = c;
    }
    return table;
  }();
  uint32_t crc = 0xFFFFFFFFU;
  for (size_t i = 0; i < size; ++i) {
    crc = kTable[(crc ^ static_cast<uint8_t>(data[i])) & 0xFFU] ^ (crc >> 8);
  }
  return crc ^ 0xFFFFFFFFU;
}

// Little-endian encoding, whatever the host.
void PutU8(std::string& s, uint8_t v) { s.push_back(static_cast<char>(v)); }
void PutU16(std::string& s, uint16_t v) {
  s.push_back(static_cast<char>(v & 0xFFU));
  s.push_back(static_cast<char>(v >> 8));
}
void PutU32(std::string& s, uint32_t v) {
  for (int i = 0; i < 4; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xFFU));
}
void PutU64(std::string& s, uint64_t v) {
  for (int i = 0; i < 8; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xFFU));
}
void PutF32(std::string& s, float v) {
  uint32_t bits = 0;
  std::memcpy(&bits, &v, 4);
  PutU32(s, bits);
}
void PutF64(std::string& s, double v) {
  uint64_t bits = 0;
  std::memcpy(&bits, &v, 8);
  PutU64(s, bits);
}

// Reads little-endian values from a buffer whose size the caller checked.
class Cursor {
 public:
  explicit Cursor(const char* data) : p_(reinterpret_cast<const unsigned char*>(data)) {}
  uint8_t U8() { return *p_++; }
  uint16_t U16() {
    const auto v = static_cast<uint16_t>(p_[0] | (p_[1] << 8));
    p_ += 2;
    return v;
  }
  uint32_t U32() {
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(p_[i]) << (8 * i);
    p_ += 4;
    return v;
  }
  uint64_t U64() {
    uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<uint64_t>(p_[i]) << (8 * i);
    p_ += 8;
    return v;
  }
  float F32() {
    const uint32_t bits = U32();
    float v = 0;
    std::memcpy(&v, &bits, 4);
    return v;
  }
  double F64() {
    const uint64_t bits = U64();
    double v = 0;
    std::memcpy(&v, &bits, 8);
    return v;
  }

 private:
  const unsigned char* p_;
};

bool HasSemantics(NodeChange::Kind kind) { return kind != NodeChange::Kind::kFree; }
bool HasLogOdds(NodeChange::Kind kind) { return kind != NodeChange::Kind::kSemantics; }

std::string FrameField(uint32_t n) { return "frame " + std::to_string(n); }

// The raw payload: the entries column by column (schemas/map_log.md), keys as differences from
// the previous entry's, which the key-ordered walk of the integrator keeps small.
void EncodeEntries(const std::vector<NodeChange>& changes, std::string& raw) {
  raw.clear();
  for (const NodeChange& c : changes) PutU8(raw, static_cast<uint8_t>(c.kind));
  for (const NodeChange& c : changes) PutU8(raw, c.depth);
  for (unsigned a = 0; a < 3; ++a) {
    uint16_t previous = 0;
    for (const NodeChange& c : changes) {
      PutU16(raw, static_cast<uint16_t>(c.key[a] - previous));
      previous = c.key[a];
    }
  }
  for (const NodeChange& c : changes) {
    if (HasLogOdds(c.kind)) PutF32(raw, c.log_odds);
  }
  for (const NodeChange& c : changes) {
    if (HasSemantics(c.kind)) PutU8(raw, c.label);
  }
  for (const NodeChange& c : changes) {
    if (HasSemantics(c.kind)) PutU16(raw, c.visits);
  }
  for (const NodeChange& c : changes) {
    if (HasSemantics(c.kind)) PutF32(raw, c.confidence);
  }
  for (const NodeChange& c : changes) {
    if (HasSemantics(c.kind)) PutU8(raw, c.has_topk ? 1 : 0);
  }
  for (const NodeChange& c : changes) {
    if (!c.has_topk) continue;
    for (uint8_t label : c.topk.label) PutU8(raw, label);
  }
  for (const NodeChange& c : changes) {
    if (!c.has_topk) continue;
    for (float p : c.topk.prob) PutF32(raw, p);
  }
}

}  // namespace

MapLogHeader MapLogHeader::From(const map::IntegratorOptions& options) {
  MapLogHeader h;
  h.resolution = options.resolution;
  h.fusion = options.fusion;
  h.prob_hit = options.prob_hit;
  h.prob_miss = options.prob_miss;
  h.clamp_min = options.clamp_min;
  h.clamp_max = options.clamp_max;
  h.occupancy_threshold = options.occupancy_threshold;
  h.num_classes = static_cast<uint16_t>(options.num_classes);
  return h;
}

void MapLogHeader::Configure(map::SemanticOcTree& tree) const {
  tree.setResolution(resolution);
  tree.setProbHit(prob_hit);
  tree.setProbMiss(prob_miss);
  tree.setClampingThresMin(clamp_min);
  tree.setClampingThresMax(clamp_max);
  tree.setOccupancyThres(occupancy_threshold);
}

// ---- Writer -------------------------------------------------------------------------------

struct MapLogWriter::Compressor {
  ZSTD_CCtx* ctx = ZSTD_createCCtx();
  ~Compressor() { ZSTD_freeCCtx(ctx); }
};

MapLogWriter::MapLogWriter(const fs::path& path, const MapLogHeader& header, int level)
    : path_(path), compressor_(std::make_unique<Compressor>()), level_(level) {
  if (level < 1 || level > ZSTD_maxCLevel()) {
    throw Error(path.string(), "level",
                "expected a zstd level 1.." + std::to_string(ZSTD_maxCLevel()));
  }
  if (compressor_->ctx == nullptr) throw Error(path.string(), "", "cannot create a zstd context");
  out_.open(path, std::ios::binary | std::ios::trunc);
  if (!out_) throw Error(path.string(), "", "cannot create file");
  std::string h;
  h.append(kMagic.data(), kMagic.size());
  PutU32(h, MapLogHeader::kFormatVersion);
  PutF64(h, header.resolution);
  PutU8(h, header.fusion == map::Fusion::kBayes ? 1 : 0);
  PutF64(h, header.prob_hit);
  PutF64(h, header.prob_miss);
  PutF64(h, header.clamp_min);
  PutF64(h, header.clamp_max);
  PutF64(h, header.occupancy_threshold);
  PutU16(h, header.num_classes);
  PutU32(h, Crc32(h.data(), h.size()));
  out_.write(h.data(), static_cast<std::streamsize>(h.size()));
  if (!out_) throw Error(path.string(), "header", "write failed");
  file_bytes_ = h.size();
}

MapLogWriter::~MapLogWriter() = default;  // without Finish the log has no end record

void MapLogWriter::Write(uint32_t index, std::string_view timestamp, int32_t iteration,
                         const std::vector<map::NodeChange>& changes) {
  const std::string field = FrameField(frames_);
  if (finished_) throw Error(path_.string(), field, "write after the end record");
  if (timestamp.size() > UINT16_MAX) throw Error(path_.string(), field, "timestamp too long");
  if (changes.size() > kMaxEntries) throw Error(path_.string(), field, "too many entries");
  for (size_t i = 0; i < changes.size(); ++i) {
    const NodeChange& c = changes[i];
    const bool known = c.kind == NodeChange::Kind::kFree || c.kind == NodeChange::Kind::kOccupied ||
                       c.kind == NodeChange::Kind::kSemantics;
    if (!known || c.depth > 16 || (c.has_topk && !HasSemantics(c.kind))) {
      throw Error(path_.string(), field, "entry " + std::to_string(i) + ": not a valid change");
    }
  }
  EncodeEntries(changes, raw_);
  packed_.resize(ZSTD_compressBound(raw_.size()));
  const size_t packed = ZSTD_compressCCtx(compressor_->ctx, packed_.data(), packed_.size(),
                                          raw_.data(), raw_.size(), level_);
  if (ZSTD_isError(packed) != 0) {
    throw Error(path_.string(), field, std::string("zstd: ") + ZSTD_getErrorName(packed));
  }
  block_.clear();
  PutU8(block_, static_cast<uint8_t>(kFrameRecord));
  PutU32(block_, index);
  PutU32(block_, static_cast<uint32_t>(iteration));
  PutU16(block_, static_cast<uint16_t>(timestamp.size()));
  block_.append(timestamp);
  PutU32(block_, static_cast<uint32_t>(changes.size()));
  PutU32(block_, static_cast<uint32_t>(raw_.size()));
  PutU32(block_, static_cast<uint32_t>(packed));
  block_.append(packed_.data(), packed);
  PutU32(block_, Crc32(block_.data(), block_.size()));
  out_.write(block_.data(), static_cast<std::streamsize>(block_.size()));
  if (!out_) throw Error(path_.string(), field, "write failed");
  ++frames_;
  entries_ += changes.size();
  raw_bytes_ += raw_.size();
  compressed_bytes_ += packed;
  file_bytes_ += block_.size();
}

void MapLogWriter::Finish() {
  if (finished_) return;
  block_.clear();
  PutU8(block_, static_cast<uint8_t>(kEndRecord));
  PutU32(block_, frames_);
  PutU32(block_, Crc32(block_.data(), block_.size()));
  out_.write(block_.data(), static_cast<std::streamsize>(block_.size()));
  out_.close();
  if (!out_) throw Error(path_.string(), FrameField(frames_), "write failed (end record)");
  file_bytes_ += block_.size();
  finished_ = true;
}

// ---- Reader -------------------------------------------------------------------------------

struct MapLogReader::Decompressor {
  ZSTD_DCtx* ctx = ZSTD_createDCtx();
  ~Decompressor() { ZSTD_freeDCtx(ctx); }
};

MapLogReader::~MapLogReader() = default;

void MapLogReader::Fail(const std::string& field, const std::string& what) {
  error_field_ = field;
  error_what_ = what;
  throw Error(path_.string(), field, what);
}

void MapLogReader::ReadExactly(char* data, size_t size, const std::string& field) {
  if (size > file_size_ - offset_) {
    Fail(field, "truncated: the file ends " + std::to_string(size - (file_size_ - offset_)) +
                    " bytes short of this record's end");
  }
  in_.read(data, static_cast<std::streamsize>(size));
  if (!in_) Fail(field, "read failed");
  offset_ += size;
}

MapLogReader::MapLogReader(const fs::path& path)
    : path_(path), decompressor_(std::make_unique<Decompressor>()) {
  std::error_code ec;
  file_size_ = fs::file_size(path, ec);
  if (ec) throw Error(path.string(), "", "cannot open map change log: " + ec.message());
  in_.open(path, std::ios::binary);
  if (!in_) throw Error(path.string(), "", "cannot open map change log");
  if (decompressor_->ctx == nullptr) throw Error(path.string(), "", "cannot create a zstd context");
  const std::string field = "header";
  std::string h(kHeaderSize, '\0');
  if (file_size_ >= kMagic.size()) {
    ReadExactly(h.data(), kMagic.size(), field);
    if (std::memcmp(h.data(), kMagic.data(), kMagic.size()) != 0) {
      Fail(field, "not a map change log (bad magic)");
    }
  }
  ReadExactly(h.data() + offset_, kHeaderSize - offset_, field);
  Cursor c(h.data() + kMagic.size());
  const uint32_t version = c.U32();
  if (version != MapLogHeader::kFormatVersion) {
    Fail(field, "format version " + std::to_string(version) + ", this reader reads version " +
                    std::to_string(MapLogHeader::kFormatVersion));
  }
  header_.resolution = c.F64();
  const uint8_t fusion = c.U8();
  header_.prob_hit = c.F64();
  header_.prob_miss = c.F64();
  header_.clamp_min = c.F64();
  header_.clamp_max = c.F64();
  header_.occupancy_threshold = c.F64();
  header_.num_classes = c.U16();
  const uint32_t crc = c.U32();
  if (crc != Crc32(h.data(), kHeaderSize - 4)) Fail(field, "checksum mismatch");
  // Written by a writer of this version, yet not a configuration the integrator accepts.
  const MapLogHeader& m = header_;
  const bool valid = fusion <= 1 && m.resolution > 0.001 && m.resolution < 10 && m.prob_hit > 0.5 &&
                     m.prob_hit < 1 && m.prob_miss > 0 && m.prob_miss < 0.5 && m.clamp_min > 0 &&
                     m.clamp_min < m.clamp_max && m.clamp_max < 1 && m.occupancy_threshold > 0 &&
                     m.occupancy_threshold < 1;
  if (!valid) Fail(field, "occupancy parameters or fusion mode out of range");
  header_.fusion = fusion == 1 ? map::Fusion::kBayes : map::Fusion::kMax;
}

// The end record after the type byte: its frame count must be the frames read, and nothing may
// follow it.
void MapLogReader::ReadEndRecord(const std::string& field) {
  block_.resize(9);
  ReadExactly(block_.data() + 1, 8, field);
  Cursor c(block_.data() + 1);
  const uint32_t count = c.U32();
  if (c.U32() != Crc32(block_.data(), 5)) Fail(field, "checksum mismatch (end record)");
  if (count != frames_) {
    Fail(field, "end record counts " + std::to_string(count) + " frames, the file holds " +
                    std::to_string(frames_));
  }
  if (offset_ != file_size_) {
    Fail(field, std::to_string(file_size_ - offset_) + " bytes after the end record");
  }
  ended_ = true;
}

// A frame block after the type byte: its metadata into `frame`, its entries decompressed into
// raw_; returns the entry count and their raw size.
MapLogReader::BlockSizes MapLogReader::ReadFrameBlock(const std::string& field,
                                                     MapLogFrame& frame) {
  // Type, index, iteration, timestamp length.
  block_.resize(11);
  ReadExactly(block_.data() + 1, 10, field);
  const uint16_t timestamp_size = Cursor(block_.data() + 9).U16();
  // Timestamp, entry count, raw and compressed sizes.
  block_.resize(11 + timestamp_size + 12);
  ReadExactly(block_.data() + 11, timestamp_size + 12U, field);
  Cursor sizes(block_.data() + 11 + timestamp_size);
  const uint32_t n = sizes.U32();
  const uint32_t raw_size = sizes.U32();
  const uint32_t packed_size = sizes.U32();
  const size_t fixed = block_.size();
  // The payload and the checksum; a corrupt size shows as truncation or as a checksum mismatch.
  if (static_cast<uint64_t>(packed_size) + 4 > file_size_ - offset_) {
    Fail(field, "truncated: the file ends inside the frame's entries");
  }
  block_.resize(fixed + packed_size + 4);
  ReadExactly(block_.data() + fixed, packed_size + 4U, field);
  const uint32_t crc = Cursor(block_.data() + fixed + packed_size).U32();
  if (crc != Crc32(block_.data(), fixed + packed_size)) Fail(field, "checksum mismatch");

  Cursor meta(block_.data() + 1);
  frame.index = meta.U32();
  frame.iteration = static_cast<int32_t>(meta.U32());
  frame.timestamp.assign(block_.data() + 11, timestamp_size);
  if (n > kMaxEntries || raw_size < kBaseBytes * n ||
      raw_size > (kBaseBytes + kLogOddsBytes + kSemanticsBytes + kTopKBytes) * n) {
    Fail(field, std::to_string(n) + " entries cannot take " + std::to_string(raw_size) + " bytes");
  }
  raw_.resize(raw_size + 1U);  // + 1: never a zero-sized buffer
  const size_t got = ZSTD_decompressDCtx(decompressor_->ctx, raw_.data(), raw_.size(),
                                         block_.data() + fixed, packed_size);
  if (ZSTD_isError(got) != 0) Fail(field, std::string("zstd: ") + ZSTD_getErrorName(got));
  if (got != raw_size) {
    Fail(field, "entries decompress to " + std::to_string(got) + " bytes, expected " +
                    std::to_string(raw_size));
  }

  return {n, raw_size};
}

// The entries' kinds and top-k flags decide which columns each has: checks them against the
// raw size and sets every change's kind.
void MapLogReader::CheckEntryLayout(const std::string& field, const BlockSizes& sizes,
                                    std::vector<NodeChange>& changes) {
  const uint32_t n = sizes.entries;
  const uint32_t raw_size = sizes.raw_bytes;
  // Kinds and has_topk decide which columns an entry has: check them and the size first.
  changes.assign(n, NodeChange{});
  size_t with_log_odds = 0;
  size_t with_semantics = 0;
  for (uint32_t i = 0; i < n; ++i) {
    const auto kind = static_cast<uint8_t>(raw_[i]);
    if (kind > static_cast<uint8_t>(NodeChange::Kind::kSemantics)) {
      Fail(field, "entry " + std::to_string(i) + ": unknown kind " + std::to_string(kind));
    }
    changes[i].kind = static_cast<NodeChange::Kind>(kind);
    if (HasLogOdds(changes[i].kind)) ++with_log_odds;
    if (HasSemantics(changes[i].kind)) ++with_semantics;
  }
  // Offset of the has_topk column: after kinds, depths, keys, log-odds, labels, visits and
  // confidences.
  const size_t topk_flags = kBaseBytes * n + kLogOddsBytes * with_log_odds + 7 * with_semantics;
  if (raw_size < topk_flags + with_semantics) {
    Fail(field, "entries shorter than their kinds need");
  }
  size_t with_topk = 0;
  for (size_t s = 0; s < with_semantics; ++s) {
    const auto flag = static_cast<uint8_t>(raw_[topk_flags + s]);
    if (flag > 1) Fail(field, "has_topk " + std::to_string(flag) + ", expected 0 or 1");
    with_topk += flag;
  }
  const size_t expected = kBaseBytes * n + kLogOddsBytes * with_log_odds +
                          kSemanticsBytes * with_semantics + kTopKBytes * with_topk;
  if (raw_size != expected) {
    Fail(field, "entries take " + std::to_string(raw_size) + " bytes, their kinds need " +
                    std::to_string(expected));
  }
}

// The columns of checked entries: depths, delta-coded keys, log-odds, semantics, top-k.
void MapLogReader::ReadColumns(const std::string& field, std::vector<NodeChange>& changes) {
  const auto n = static_cast<uint32_t>(changes.size());
  Cursor c(raw_.data() + n);
  for (uint32_t i = 0; i < n; ++i) {
    changes[i].depth = c.U8();
    if (changes[i].depth > 16) {
      Fail(field, "entry " + std::to_string(i) + ": depth " + std::to_string(changes[i].depth) +
                      ", expected 0..16");
    }
  }
  for (unsigned a = 0; a < 3; ++a) {
    uint16_t previous = 0;
    for (uint32_t i = 0; i < n; ++i) {
      previous = static_cast<uint16_t>(previous + c.U16());
      changes[i].key[a] = previous;
    }
  }
  for (NodeChange& ch : changes) {
    if (HasLogOdds(ch.kind)) ch.log_odds = c.F32();
  }
  for (NodeChange& ch : changes) {
    if (HasSemantics(ch.kind)) ch.label = c.U8();
  }
  for (NodeChange& ch : changes) {
    if (HasSemantics(ch.kind)) ch.visits = c.U16();
  }
  for (NodeChange& ch : changes) {
    if (HasSemantics(ch.kind)) ch.confidence = c.F32();
  }
  for (NodeChange& ch : changes) {
    if (HasSemantics(ch.kind)) ch.has_topk = c.U8() != 0;
  }
  for (NodeChange& ch : changes) {
    if (!ch.has_topk) continue;
    for (uint8_t& label : ch.topk.label) label = c.U8();
  }
  for (NodeChange& ch : changes) {
    if (!ch.has_topk) continue;
    for (float& p : ch.topk.prob) p = c.F32();
  }
  for (uint32_t i = 0; i < n; ++i) {
    if (HasLogOdds(changes[i].kind) && !std::isfinite(changes[i].log_odds)) {
      Fail(field, "entry " + std::to_string(i) + ": log-odds not finite");
    }
  }
}

bool MapLogReader::Next(MapLogFrame& frame) {
  if (!error_field_.empty()) throw Error(path_.string(), error_field_, error_what_);
  if (ended_) return false;
  const std::string field = FrameField(frames_);
  if (offset_ == file_size_) {
    Fail(field, "missing end record: the file ends after " + std::to_string(frames_) +
                    " frames (the writer did not finish)");
  }
  block_.resize(1);
  ReadExactly(block_.data(), 1, field);
  if (block_[0] == kEndRecord) {
    ReadEndRecord(field);
    return false;
  }
  if (block_[0] != kFrameRecord) {
    Fail(field, "unknown record type " + std::to_string(static_cast<uint8_t>(block_[0])));
  }
  const BlockSizes sizes = ReadFrameBlock(field, frame);
  CheckEntryLayout(field, sizes, frame.changes);
  ReadColumns(field, frame.changes);
  ++frames_;
  return true;
}

// ---- MapStates ----------------------------------------------------------------------------

MapStates::MapStates(const fs::path& path) : reader_(path), tree_(reader_.header().resolution) {
  reader_.header().Configure(tree_);
}

bool MapStates::Next() {
  if (!reader_.Next(frame_)) return false;
  try {
    map::ApplyChanges(tree_, frame_.changes);
  } catch (const Error& e) {
    throw Error(reader_.path().string(), FrameField(reader_.frames_read() - 1),
                e.field() + ": " + e.message());
  }
  return true;
}

}  // namespace semexp::io
