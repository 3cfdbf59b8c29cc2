#pragma once

// OMG CDR as ROS 2 serializes messages: a 4-byte encapsulation header (0x00 0x00 big-endian,
// 0x00 0x01 little-endian, then 2 option bytes), primitives aligned to their size relative to
// the payload start, strings and sequences prefixed by a uint32 count.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace semexp::import::rosbag2 {

class CdrReader {
 public:
  // `message` is the whole serialized message. Errors are Error(file, field, ...) where `field`
  // names the topic and message index, e.g. "/camera/image message 12".
  CdrReader(std::span<const uint8_t> message, std::string file, std::string field);

  uint8_t U8(const char* what);
  bool Bool(const char* what) { return U8(what) != 0; }
  int32_t I32(const char* what);
  uint32_t U32(const char* what);
  float F32(const char* what);
  double F64(const char* what);
  std::string String(const char* what);
  // A sequence's element count, checked against the bytes left (each element >= min_size).
  uint32_t SequenceLength(size_t min_size, const char* what);
  // `n` raw bytes (uint8[] payloads), pointing into the message.
  std::span<const uint8_t> Bytes(size_t n, const char* what);

  bool big_endian() const { return big_endian_; }
  [[noreturn]] void Fail(const std::string& message) const;

 private:
  const uint8_t* Take(size_t size, size_t align, const char* what);
  template <typename T>
  T Read(const char* what);

  std::span<const uint8_t> payload_;  // after the encapsulation header
  size_t pos_ = 0;
  bool big_endian_ = false;
  std::string file_;
  std::string field_;
};

}  // namespace semexp::import::rosbag2
