#pragma once

// Block-wise file I/O for the PCD reader and writer (internal to pipeline/cloud). A 640x480 cloud
// is ~12 MB: copying it whole into fresh memory (or mapping it) costs several times what parsing
// or filling it does, so both stream through one reused 1 MiB buffer.

#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

namespace semexp::io::pcd {

namespace fs = std::filesystem;

inline constexpr size_t kBlock = size_t{1} << 20;

// Reads a file front to back. Errors name the file.
class BlockReader {
 public:
  explicit BlockReader(const fs::path& path);  // opens and reads the first block
  BlockReader(const BlockReader&) = delete;
  BlockReader& operator=(const BlockReader&) = delete;
  ~BlockReader();

  size_t file_size() const { return size_; }
  // The bytes read but not consumed yet.
  std::string_view pending() const { return {buffer_.get() + pos_, end_ - pos_}; }
  void Consume(size_t n) { pos_ += n; }
  // Keeps the pending bytes and reads more after them; false at the end of the file.
  bool Fill();
  // Moves the next `n` bytes (pending ones first) into `out`, reading the rest straight from the
  // file; false when the file ends first.
  bool Read(char* out, size_t n);

 private:
  [[noreturn]] void Fail(const std::string& what) const;

  std::string file_;
  std::unique_ptr<char[]> buffer_;  // kBlock bytes, uninitialised on purpose
  size_t pos_ = 0;
  size_t end_ = 0;
  size_t size_ = 0;
  int fd_ = -1;
};

// Writes a file under a temporary name beside it, then fsync and rename on Commit() (what
// core's WriteFileAtomic does, without the whole file in memory). Without Commit() the temporary
// is removed and `path` is untouched. Errors name the file.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(const fs::path& path);
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;
  ~AtomicFileWriter();

  // Room for `n` (≤ kBlock) bytes, to be filled by the caller before the next call.
  char* Next(size_t n) {
    if (used_ + n > kBlock) Flush();
    char* out = buffer_.get() + used_;
    used_ += n;
    return out;
  }
  void Append(std::string_view bytes);
  void Commit();

 private:
  void Flush();
  [[noreturn]] void Fail(const std::string& what) const;

  fs::path path_;
  std::string tmp_;
  std::unique_ptr<char[]> buffer_;  // kBlock bytes, uninitialised on purpose
  size_t used_ = 0;
  int fd_ = -1;
  bool committed_ = false;
};

}  // namespace semexp::io::pcd
