#include "pipeline/import/rosbag2/cdr.h"

#include <bit>
#include <cstdio>
#include <cstring>

#include "pipeline/core/error.h"

namespace semexp::import::rosbag2 {

CdrReader::CdrReader(std::span<const uint8_t> message, std::string file, std::string field)
    : file_(std::move(file)), field_(std::move(field)) {
  if (message.size() < 4)
    Fail("message of " + std::to_string(message.size()) + " bytes has no CDR header");
  if (message[0] != 0 || message[1] > 1) {
    char id[8];
    std::snprintf(id, sizeof(id), "%02x%02x", message[0], message[1]);
    Fail(std::string("unsupported CDR encapsulation 0x") + id +
         " (expected plain CDR, 0x0000 or 0x0001)");
  }
  big_endian_ = message[1] == 0;
  payload_ = message.subspan(4);
}

void CdrReader::Fail(const std::string& message) const { throw Error(file_, field_, message); }

const uint8_t* CdrReader::Take(size_t size, size_t align, const char* what) {
  const size_t start = (pos_ + align - 1) / align * align;
  if (start > payload_.size() || size > payload_.size() - start) {
    Fail(std::string("message ends inside ") + what + " (needs " + std::to_string(size) +
         " bytes at payload offset " + std::to_string(start) + ", message payload has " +
         std::to_string(payload_.size()) + ")");
  }
  pos_ = start + size;
  return payload_.data() + start;
}

template <typename T>
T CdrReader::Read(const char* what) {
  const uint8_t* p = Take(sizeof(T), sizeof(T), what);
  uint8_t bytes[sizeof(T)];
  std::memcpy(bytes, p, sizeof(T));
  if (big_endian_ != (std::endian::native == std::endian::big)) {
    for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(bytes[i], bytes[sizeof(T) - 1 - i]);
  }
  T value;
  std::memcpy(&value, bytes, sizeof(T));
  return value;
}

uint8_t CdrReader::U8(const char* what) { return *Take(1, 1, what); }
int32_t CdrReader::I32(const char* what) { return Read<int32_t>(what); }
uint32_t CdrReader::U32(const char* what) { return Read<uint32_t>(what); }
float CdrReader::F32(const char* what) { return Read<float>(what); }
double CdrReader::F64(const char* what) { return Read<double>(what); }

std::string CdrReader::String(const char* what) {
  const uint32_t n = U32(what);
  if (n == 0) return "";  // some writers omit the terminator of an empty string
  const uint8_t* p = Take(n, 1, what);
  if (p[n - 1] != 0) Fail(std::string(what) + ": string is not NUL-terminated");
  return std::string(reinterpret_cast<const char*>(p), n - 1);
}

uint32_t CdrReader::SequenceLength(size_t min_size, const char* what) {
  const uint32_t n = U32(what);
  if (min_size > 0 && n > (payload_.size() - pos_) / min_size) {
    Fail(std::string(what) + ": sequence of " + std::to_string(n) + " elements exceeds the " +
         std::to_string(payload_.size() - pos_) + " bytes left");
  }
  return n;
}

std::span<const uint8_t> CdrReader::Bytes(size_t n, const char* what) {
  return {Take(n, 1, what), n};
}

}  // namespace semexp::import::rosbag2
