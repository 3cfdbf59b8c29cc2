#include "pipeline/core/fs.h"

#include <fcntl.h>
#include <openssl/evp.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <memory>
#include <regex>

#include "pipeline/core/error.h"

namespace semexp {
namespace {

std::string ErrnoText() { return std::strerror(errno); }

constexpr std::string_view kStagingInfix = ".tmp-";

// ".NAME.tmp-": every staging name of `target`, whatever the pid.
std::string StagingPrefix(const fs::path& target) {
  // Built piecewise: GCC 12 warns falsely (-Wrestrict) on "literal" + std::string&&.
  std::string prefix = ".";
  prefix += target.filename().string();
  prefix += kStagingInfix;
  return prefix;
}

void WriteAll(int fd, std::string_view bytes, const fs::path& path) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw Error(path.string(), "", "write failed: " + ErrnoText());
    done += static_cast<size_t>(n);
  }
}

struct EvpDeleter {
  void operator()(EVP_MD_CTX* ctx) const { EVP_MD_CTX_free(ctx); }
};

class Sha256Hasher {
 public:
  Sha256Hasher() : ctx_(EVP_MD_CTX_new()) {
    if (!ctx_ || EVP_DigestInit_ex(ctx_.get(), EVP_sha256(), nullptr) != 1) {
      throw Error("", "sha256", "OpenSSL digest init failed");
    }
  }
  void Update(const void* data, size_t size) { EVP_DigestUpdate(ctx_.get(), data, size); }
  std::string Hex() {
    std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
    unsigned int len = 0;
    EVP_DigestFinal_ex(ctx_.get(), digest.data(), &len);
    static constexpr char kHex[] = "0123456789abcdef";
    std::string hex;
    for (unsigned int i = 0; i < len; ++i) {
      hex += kHex[digest[i] >> 4];
      hex += kHex[digest[i] & 15];
    }
    return hex;
  }

 private:
  std::unique_ptr<EVP_MD_CTX, EvpDeleter> ctx_;
};

}  // namespace

fs::path StagingName(const fs::path& target) {
  return target.parent_path() / (StagingPrefix(target) + std::to_string(::getpid()));
}

bool IsStagingName(std::string_view name) { return name.find(kStagingInfix) != name.npos; }

bool IsOwnStagingName(std::string_view name) {
  std::string suffix(kStagingInfix);
  suffix += std::to_string(::getpid());
  return name.size() > suffix.size() && name.ends_with(suffix);
}

std::string PublishedPath(const std::string& path) {
  static const std::regex kStaged(R"((^|/)\.([^/]+)\.tmp-[0-9]+(/|$))");
  return std::regex_replace(path, kStaged, "$1$2$3");
}

void WriteFileAtomic(const fs::path& path, std::string_view bytes) {
  const fs::path tmp = StagingName(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw Error(path.string(), "", "cannot create file: " + ErrnoText());
  try {
    WriteAll(fd, bytes, path);
    if (::fsync(fd) != 0) throw Error(path.string(), "", "fsync failed: " + ErrnoText());
  } catch (...) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw;
  }
  if (::close(fd) != 0) {
    ::unlink(tmp.c_str());
    throw Error(path.string(), "", "close failed: " + ErrnoText());
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    ::unlink(tmp.c_str());
    throw Error(path.string(), "", "rename failed: " + ErrnoText());
  }
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string(), "", "cannot open file");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw Error(path.string(), "", "read failed");
  return bytes;
}

std::string Sha256(std::string_view bytes) {
  Sha256Hasher hasher;
  hasher.Update(bytes.data(), bytes.size());
  return hasher.Hex();
}

std::string Sha256File(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string(), "", "cannot open file for hashing");
  Sha256Hasher hasher;
  std::array<char, 1 << 16> buffer{};
  while (in) {
    in.read(buffer.data(), buffer.size());
    hasher.Update(buffer.data(), static_cast<size_t>(in.gcount()));
  }
  if (in.bad()) throw Error(path.string(), "", "read failed while hashing");
  return hasher.Hex();
}

void EnsureWritableDir(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error(dir.string(), "", "cannot create directory: " + ec.message());
  if (!fs::is_directory(dir)) throw Error(dir.string(), "", "not a directory");
  if (::access(dir.c_str(), W_OK | X_OK) != 0) {
    throw Error(dir.string(), "", "directory is not writable: " + ErrnoText());
  }
}

std::string RelativeTo(const fs::path& path, const fs::path& base) {
  const fs::path rel = fs::weakly_canonical(path).lexically_relative(fs::weakly_canonical(base));
  if (rel.empty() || *rel.begin() == "..") return path.string();
  return rel.generic_string();
}

StagingFile::StagingFile(fs::path target)
    : target_(std::move(target)), staging_(StagingName(target_)) {}

StagingFile::~StagingFile() {
  if (!committed_) {
    std::error_code ignored;
    fs::remove(staging_, ignored);
  }
}

void StagingFile::Commit() {
  std::error_code ec;
  fs::rename(staging_, target_, ec);
  if (ec) throw Error(target_.string(), "", "cannot publish: " + ec.message());
  committed_ = true;
}

StagingDir::StagingDir(fs::path target) : target_(std::move(target)) {
  const fs::path parent = target_.parent_path().empty() ? fs::path(".") : target_.parent_path();
  EnsureWritableDir(parent);
  const std::string stem = StagingPrefix(target_);
  // A killed earlier run may have left its staging directory behind: nothing in it is valid.
  for (const auto& entry : fs::directory_iterator(parent)) {
    if (entry.path().filename().string().rfind(stem, 0) == 0) fs::remove_all(entry.path());
  }
  staging_ = parent / StagingName(target_).filename();
  std::error_code ec;
  fs::create_directory(staging_, ec);
  if (ec) throw Error(staging_.string(), "", "cannot create directory: " + ec.message());
}

StagingDir::~StagingDir() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

void StagingDir::Commit() {
  std::error_code ec;
  const fs::path old = staging_.string() + ".old";
  if (fs::exists(target_)) {
    fs::rename(target_, old, ec);
    if (ec) throw Error(target_.string(), "", "cannot replace: " + ec.message());
  }
  fs::rename(staging_, target_, ec);
  if (ec) throw Error(target_.string(), "", "cannot publish: " + ec.message());
  committed_ = true;
  fs::remove_all(old, ec);
}

}  // namespace semexp
