#include "pipeline/import/rosbag2/mcap.h"

#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <string>

#include "pipeline/core/error.h"

namespace semexp::import::rosbag2 {

namespace {

constexpr uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum Opcode : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kDataEnd = 0x0F,
};

// Little-endian fields of one record's content; overruns throw naming the file and offset.
class Fields {
 public:
  Fields(std::span<const uint8_t> bytes, const std::string& file, std::string where)
      : bytes_(bytes), file_(file), where_(std::move(where)) {}

  template <typename T>
  T Read(const char* what) {
    const uint8_t* p = Take(sizeof(T), what);
    T value = 0;
    for (size_t i = 0; i < sizeof(T); ++i) value |= static_cast<T>(T(p[i]) << (8 * i));
    return value;
  }
  std::string String(const char* what) {
    const uint32_t n = Read<uint32_t>(what);
    const uint8_t* p = Take(n, what);
    return std::string(reinterpret_cast<const char*>(p), n);
  }
  std::span<const uint8_t> Bytes(uint64_t n, const char* what) {
    const uint8_t* p = Take(n, what);
    return {p, static_cast<size_t>(n)};
  }
  std::span<const uint8_t> Rest() { return Bytes(bytes_.size() - pos_, "data"); }

 private:
  const uint8_t* Take(uint64_t n, const char* what) {
    if (n > bytes_.size() - pos_) {
      throw Error(file_, where_ + " " + what,
                  "record ends early (needs " + std::to_string(n) + " bytes, " +
                      std::to_string(bytes_.size() - pos_) + " left)");
    }
    const uint8_t* p = bytes_.data() + pos_;
    pos_ += static_cast<size_t>(n);
    return p;
  }

  std::span<const uint8_t> bytes_;
  size_t pos_ = 0;
  const std::string& file_;
  std::string where_;
};

struct Channel {
  TopicInfo topic;
  uint16_t schema_id = 0;
};

class McapReader {
 public:
  McapReader(const fs::path& path, const RawMessageFn* fn) : file_(path.string()), fn_(fn) {}

  void Run() {
    std::ifstream in(file_, std::ios::binary);
    Require(in.good(), file_, "file", "cannot open");
    in.seekg(0, std::ios::end);
    const uint64_t size = static_cast<uint64_t>(in.tellg());
    in.seekg(0);
    uint8_t magic[8];
    Require(size >= 8 && in.read(reinterpret_cast<char*>(magic), 8) &&
                std::memcmp(magic, kMagic, 8) == 0,
            file_, "magic", "not an MCAP file (expected \\x89MCAP0\\r\\n)");
    uint64_t offset = 8;
    std::vector<uint8_t> content;
    while (true) {
      Require(size - offset >= 9, file_, "offset " + std::to_string(offset),
              "file ends before the footer (truncated MCAP)");
      uint8_t head[9];
      in.read(reinterpret_cast<char*>(head), 9);
      uint64_t length = 0;
      for (int i = 0; i < 8; ++i) length |= uint64_t(head[1 + i]) << (8 * i);
      const std::string where = "record 0x" + Hex(head[0]) + " at offset " + std::to_string(offset);
      Require(length <= size - offset - 9, file_, where,
              "record of " + std::to_string(length) + " bytes runs past the end of the file (" +
                  std::to_string(size) + " bytes; truncated MCAP)");
      content.resize(static_cast<size_t>(length));
      Require(static_cast<bool>(in.read(reinterpret_cast<char*>(content.data()),
                                        static_cast<std::streamsize>(length))),
              file_, where, "read failed");
      offset += 9 + length;
      if (head[0] == kFooter) break;
      Record(head[0], content, where, /*in_chunk=*/false);
    }
    uint8_t tail[8];
    Require(size - offset == 8 && in.read(reinterpret_cast<char*>(tail), 8) &&
                std::memcmp(tail, kMagic, 8) == 0,
            file_, "offset " + std::to_string(offset),
            "expected the closing magic after the footer");
  }

  std::vector<TopicInfo> Topics() const {
    std::vector<TopicInfo> topics;
    for (const uint16_t id : channel_order_) topics.push_back(Resolve(channels_.at(id)));
    return topics;
  }

 private:
  static std::string Hex(uint8_t v) {
    static const char* kHex = "0123456789abcdef";
    return {kHex[v >> 4], kHex[v & 15]};
  }

  void Record(uint8_t op, std::span<const uint8_t> content, const std::string& where,
              bool in_chunk) {
    Fields f(content, file_, where);
    switch (op) {
      case kSchema: {
        const uint16_t id = f.Read<uint16_t>("schema id");
        schemas_[id] = f.String("schema name");
        break;
      }
      case kChannel: {
        const uint16_t id = f.Read<uint16_t>("channel id");
        Channel channel;
        channel.schema_id = f.Read<uint16_t>("schema_id");
        channel.topic.name = f.String("topic");
        channel.topic.serialization_format = f.String("message_encoding");
        if (channels_.emplace(id, channel).second) channel_order_.push_back(id);
        break;
      }
      case kMessage: {
        const uint16_t channel_id = f.Read<uint16_t>("channel_id");
        f.Read<uint32_t>("sequence");
        const uint64_t log_time = f.Read<uint64_t>("log_time");
        f.Read<uint64_t>("publish_time");
        const auto data = f.Rest();
        const auto it = channels_.find(channel_id);
        Require(it != channels_.end(), file_, where,
                "message on channel " + std::to_string(channel_id) + " before its Channel record");
        if (*fn_) {
          auto& resolved = resolved_[channel_id];
          if (resolved.name.empty()) resolved = Resolve(it->second);
          (*fn_)(resolved, static_cast<int64_t>(log_time), data);
        }
        break;
      }
      case kChunk:
        Require(!in_chunk, file_, where, "chunk inside a chunk");
        Chunk(f, where);
        break;
      default:
        break;  // Header, DataEnd, indexes, statistics, attachments, metadata: not needed.
    }
  }

  void Chunk(Fields& f, const std::string& where) {
    f.Read<uint64_t>("message_start_time");
    f.Read<uint64_t>("message_end_time");
    const uint64_t uncompressed_size = f.Read<uint64_t>("uncompressed_size");
    const uint32_t crc = f.Read<uint32_t>("uncompressed_crc");
    const std::string compression = f.String("compression");
    const auto records = f.Bytes(f.Read<uint64_t>("records length"), "records");
    std::span<const uint8_t> plain = records;
    if (compression.empty()) {
      Require(records.size() == uncompressed_size, file_, where + " uncompressed_size",
              "is " + std::to_string(uncompressed_size) + ", records hold " +
                  std::to_string(records.size()) + " bytes");
    } else {
      Require(uncompressed_size <= (uint64_t(1) << 34), file_, where + " uncompressed_size",
              "implausibly large (" + std::to_string(uncompressed_size) + ")");
      // The buffer grows with what the data really decompresses to: a few bytes claiming GBs
      // must not allocate them (found by tests/fuzz/fuzz_mcap).
      size_t produced = 0;
      if (compression == "zstd") {
        produced = Zstd(records, uncompressed_size, where);
      } else if (compression == "lz4") {
        produced = Lz4(records, uncompressed_size, where);
      } else {
        throw Error(file_, where + " compression",
                    "unsupported chunk compression '" + compression + "' (expected '', lz4, zstd)");
      }
      Require(produced == uncompressed_size, file_, where + " uncompressed_size",
              "is " + std::to_string(uncompressed_size) + ", " + compression + " gave " +
                  std::to_string(produced));
      plain = std::span<const uint8_t>(buffer_.data(), produced);
    }
    if (crc != 0) {
      uLong actual = crc32(0L, Z_NULL, 0);
      // zlib takes uInt lengths: feed large chunks in pieces.
      for (size_t pos = 0; pos < plain.size();) {
        const size_t n = std::min<size_t>(plain.size() - pos, 1u << 30);
        actual = crc32(actual, plain.data() + pos, static_cast<uInt>(n));
        pos += n;
      }
      Require(actual == crc, file_, where + " uncompressed_crc",
              "CRC mismatch (stored " + std::to_string(crc) + ", computed " +
                  std::to_string(actual) + ")");
    }
    // Parsed in place: a chunk cannot nest another, so buffer_ stays untouched meanwhile.
    size_t pos = 0;
    while (pos < plain.size()) {
      const std::string inner = where + " inner offset " + std::to_string(pos);
      Require(plain.size() - pos >= 9, file_, inner, "chunk records end inside a record header");
      const uint8_t op = plain[pos];
      uint64_t length = 0;
      for (int i = 0; i < 8; ++i) length |= uint64_t(plain[pos + 1 + i]) << (8 * i);
      Require(length <= plain.size() - pos - 9, file_, inner,
              "record runs past the end of its chunk");
      Record(op, std::span<const uint8_t>(plain.data() + pos + 9, static_cast<size_t>(length)),
             inner, /*in_chunk=*/true);
      pos += 9 + static_cast<size_t>(length);
    }
  }

  // Room for more output after `used` bytes: doubles the buffer, never past `limit` (the chunk's
  // uncompressed_size). False when the buffer already holds `limit` bytes.
  bool Grow(size_t used, uint64_t limit) {
    if (buffer_.size() > limit) buffer_.resize(static_cast<size_t>(limit));  // an earlier chunk's
    if (used < buffer_.size()) return true;
    if (used >= limit) return false;
    const uint64_t want = std::max<uint64_t>(uint64_t{1} << 16, uint64_t{used} * 2);
    buffer_.resize(static_cast<size_t>(std::min(want, limit)));
    return true;
  }

  // Decompresses a zstd chunk into buffer_; returns the bytes produced (≤ limit).
  size_t Zstd(std::span<const uint8_t> records, uint64_t limit, const std::string& where) {
    std::unique_ptr<ZSTD_DCtx, decltype(&ZSTD_freeDCtx)> ctx(ZSTD_createDCtx(), &ZSTD_freeDCtx);
    Require(ctx != nullptr, file_, where, "cannot create a zstd context");
    ZSTD_inBuffer in{records.data(), records.size(), 0};
    size_t out_pos = 0;
    size_t hint = 1;  // 0 once a frame is complete and flushed
    while (in.pos < in.size || hint != 0) {
      const bool room = Grow(out_pos, limit);
      ZSTD_outBuffer out{buffer_.data(), buffer_.size(), out_pos};
      const size_t in_before = in.pos;
      hint = ZSTD_decompressStream(ctx.get(), &out, &in);
      Require(!ZSTD_isError(hint), file_, where,
              std::string("zstd chunk does not decompress: ") + ZSTD_getErrorName(hint));
      const bool progress = in.pos != in_before || out.pos != out_pos;
      out_pos = out.pos;
      if (!progress) {
        Require(false, file_, where,
                room ? "zstd chunk does not decompress: input ends early"
                     : "zstd chunk holds more than its uncompressed_size");
      }
    }
    return out_pos;
  }

  // Decompresses an lz4 frame chunk into buffer_; returns the bytes produced (≤ limit).
  size_t Lz4(std::span<const uint8_t> records, uint64_t limit, const std::string& where) {
    LZ4F_dctx* raw = nullptr;
    Require(!LZ4F_isError(LZ4F_createDecompressionContext(&raw, LZ4F_VERSION)), file_, where,
            "cannot create an lz4 context");
    std::unique_ptr<LZ4F_dctx, decltype(&LZ4F_freeDecompressionContext)> ctx(
        raw, &LZ4F_freeDecompressionContext);
    size_t in_pos = 0, out_pos = 0, hint = 1;
    while (hint != 0) {
      const bool room = Grow(out_pos, limit);
      size_t in_n = records.size() - in_pos, out_n = buffer_.size() - out_pos;
      hint = LZ4F_decompress(ctx.get(), buffer_.data() + out_pos, &out_n, records.data() + in_pos,
                             &in_n, nullptr);
      Require(!LZ4F_isError(hint), file_, where,
              std::string("lz4 chunk does not decompress: ") + LZ4F_getErrorName(hint));
      in_pos += in_n;
      out_pos += out_n;
      if (hint != 0 && in_n == 0 && out_n == 0) {
        Require(false, file_, where,
                room ? "lz4 chunk does not decompress: input ends early"
                     : "lz4 chunk holds more than its uncompressed_size");
      }
    }
    return out_pos;
  }

  TopicInfo Resolve(const Channel& channel) const {
    TopicInfo topic = channel.topic;
    const auto it = schemas_.find(channel.schema_id);
    if (it != schemas_.end()) topic.type = it->second;
    return topic;
  }

  std::string file_;
  const RawMessageFn* fn_;
  std::map<uint16_t, std::string> schemas_;  // id → name (the ROS type)
  std::map<uint16_t, Channel> channels_;
  std::vector<uint16_t> channel_order_;
  std::map<uint16_t, TopicInfo> resolved_;  // channel → topic with its type, stable addresses
  std::vector<uint8_t> buffer_;             // decompressed chunk
};

}  // namespace

void ReadMcap(const fs::path& path, const RawMessageFn& fn) {
  McapReader reader(path, &fn);
  reader.Run();
}

std::vector<TopicInfo> ReadMcapTopics(const fs::path& path) {
  const RawMessageFn none;
  McapReader reader(path, &none);
  reader.Run();
  return reader.Topics();
}

}  // namespace semexp::import::rosbag2
