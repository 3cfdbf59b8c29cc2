#include "pipeline/io/block_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "pipeline/core/error.h"
#include "pipeline/core/fs.h"

namespace semexp::io::pcd {

BlockReader::BlockReader(const fs::path& path) : file_(path.string()), buffer_(new char[kBlock]) {
  Require(fs::exists(path), file_, "", "file not found");
  Require(fs::is_regular_file(path), file_, "", "not a regular file");
  fd_ = ::open(file_.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) Fail("cannot open");
  struct stat st {};
  if (::fstat(fd_, &st) != 0) Fail("cannot stat");
  size_ = static_cast<size_t>(st.st_size);
  Fill();
}

BlockReader::~BlockReader() {
  if (fd_ >= 0) ::close(fd_);
}

bool BlockReader::Fill() {
  std::memmove(buffer_.get(), buffer_.get() + pos_, end_ - pos_);
  end_ -= pos_;
  pos_ = 0;
  const size_t before = end_;
  while (end_ < kBlock) {
    const ssize_t n = ::read(fd_, buffer_.get() + end_, kBlock - end_);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) Fail("read failed");
    if (n == 0) break;
    end_ += static_cast<size_t>(n);
  }
  return end_ > before;
}

bool BlockReader::Read(char* out, size_t n) {
  const size_t from_buffer = std::min(n, end_ - pos_);
  std::memcpy(out, buffer_.get() + pos_, from_buffer);
  pos_ += from_buffer;
  for (size_t done = from_buffer; done < n;) {
    const ssize_t got = ::read(fd_, out + done, n - done);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) Fail("read failed");
    if (got == 0) return false;
    done += static_cast<size_t>(got);
  }
  return true;
}

void BlockReader::Fail(const std::string& what) const {
  throw Error(file_, "", what + ": " + std::strerror(errno));
}

AtomicFileWriter::AtomicFileWriter(const fs::path& path)
    : path_(path), tmp_(StagingName(path).string()), buffer_(new char[kBlock]) {
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) Fail("cannot create file");
}

AtomicFileWriter::~AtomicFileWriter() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_) ::unlink(tmp_.c_str());
}

void AtomicFileWriter::Append(std::string_view bytes) {
  while (!bytes.empty()) {
    const size_t n = std::min(bytes.size(), kBlock);
    std::memcpy(Next(n), bytes.data(), n);
    bytes.remove_prefix(n);
  }
}

void AtomicFileWriter::Commit() {
  Flush();
  if (::fsync(fd_) != 0) Fail("fsync failed");
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) Fail("close failed");
  if (::rename(tmp_.c_str(), path_.c_str()) != 0) Fail("rename failed");
  committed_ = true;
}

void AtomicFileWriter::Flush() {
  for (size_t done = 0; done < used_;) {
    const ssize_t n = ::write(fd_, buffer_.get() + done, used_ - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) Fail("write failed");
    done += static_cast<size_t>(n);
  }
  used_ = 0;
}

void AtomicFileWriter::Fail(const std::string& what) const {
  throw Error(path_.string(), "", what + ": " + std::strerror(errno));
}

}  // namespace semexp::io::pcd
