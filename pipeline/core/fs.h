#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace semexp {

namespace fs = std::filesystem;

// Writes `bytes` to `path` atomically: a temporary name beside it, fsync, then rename, so a reader
// never sees a half-written file. Throws Error naming `path`.
void WriteFileAtomic(const fs::path& path, std::string_view bytes);

// Reads a whole file; throws Error naming `path`.
std::string ReadFile(const fs::path& path);

// Lower-case hex sha256 of a file's bytes.
std::string Sha256File(const fs::path& path);
std::string Sha256(std::string_view bytes);

// Creates `dir` (and parents) and checks that files can be created in it; throws Error naming it.
void EnsureWritableDir(const fs::path& dir);

// `path` relative to `base` when it lies below it, else `path` unchanged (artifact paths).
std::string RelativeTo(const fs::path& path, const fs::path& base);

// A directory a stage fills under a temporary name and publishes with one rename, so a failed
// or killed stage leaves the previous output (or none) in place and never a partial one.
class StagingDir {
 public:
  // Stages for `target` (e.g. RUN/flight) in RUN/.flight.tmp-<pid>; removes stale leftovers.
  explicit StagingDir(fs::path target);
  ~StagingDir();
  StagingDir(const StagingDir&) = delete;
  StagingDir& operator=(const StagingDir&) = delete;

  const fs::path& path() const { return staging_; }
  const fs::path& target() const { return target_; }
  // Replaces `target` by the staged directory.
  void Commit();

 private:
  fs::path target_;
  fs::path staging_;
  bool committed_ = false;
};

}  // namespace semexp
