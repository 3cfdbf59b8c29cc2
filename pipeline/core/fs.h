#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace semexp {

namespace fs = std::filesystem;

// Writes `bytes` to `path` atomically: its staging name (StagingName), fsync, then rename, so a
// reader never sees a half-written file. Throws Error naming `path`.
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

// The temporary-name convention of work in progress, in one place: an output `target` is written
// as its hidden sibling .NAME.tmp-<pid> (the pid of the writing process) and renamed into place
// once complete. A reader never sees a partial file or directory, and what a killed stage left
// behind is recognisable by its name.
fs::path StagingName(const fs::path& target);

// Whether a file or directory name is such a staging name, or what StagingDir moves the old
// output to while it publishes (.NAME.tmp-<pid>.old): it contains ".tmp-". Run.db artifact
// listings skip them.
bool IsStagingName(std::string_view name);

// Whether a name is a staging name of this process (.NAME.tmp-<our pid>, not its .old).
bool IsOwnStagingName(std::string_view name);

// `path` with every staging name in it replaced by its target (RUN/.map.tmp-123/map.ot becomes
// RUN/map/map.ot): errors name the output the user knows, not the staged one that is gone.
std::string PublishedPath(const std::string& path);

// A file a stage writes under its staging name and publishes with one rename, so a failed or
// killed stage leaves the previous file (or none) in place and never a partial one.
class StagingFile {
 public:
  // Stages `target` (e.g. RUN/map/explore_final.ot) as RUN/map/.explore_final.ot.tmp-<pid>;
  // creates nothing itself (the caller writes path()).
  explicit StagingFile(fs::path target);
  ~StagingFile();  // removes path() unless committed
  StagingFile(const StagingFile&) = delete;
  StagingFile& operator=(const StagingFile&) = delete;

  const fs::path& path() const { return staging_; }
  const fs::path& target() const { return target_; }
  // Renames the staged file onto `target`; throws Error naming `target`.
  void Commit();

 private:
  fs::path target_;
  fs::path staging_;
  bool committed_ = false;
};

// A directory a stage fills under its staging name and publishes with one rename, so a failed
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
