#pragma once

// What every harness shares: the parsers take paths, so an input goes to a file in a private
// temporary directory (removed at exit), and our documented errors are a normal outcome.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <span>
#include <string>

#include "pipeline/core/error.h"

namespace semexp::fuzz {

namespace fs = std::filesystem;

// A directory of this process's own under $TMPDIR (or /tmp).
class TempDir {
 public:
  TempDir() {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp != nullptr ? tmp : "/tmp") + "/semexp-fuzz-XXXXXX";
    if (::mkdtemp(pattern.data()) == nullptr) std::abort();
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

inline const fs::path& Dir() {
  static const TempDir dir;
  return dir.path();
}

// Writes `bytes` to Dir()/name (replacing it) and returns the path.
inline fs::path WriteFile(const fs::path& path, std::span<const uint8_t> bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) std::abort();  // the harness's own failure, not the parser's
  return path;
}
inline fs::path WriteInput(const std::string& name, const uint8_t* data, size_t size) {
  return WriteFile(Dir() / name, {data, size});
}

// Runs `parse`; semexp::Error (and UsageError, a subclass) is the parsers' documented way to
// refuse input. Anything else propagates: libFuzzer reports an uncaught exception as a crash.
template <typename Parse>
void Expect(Parse&& parse) {
  try {
    parse();
  } catch (const Error& e) {
    // SEMEXP_FUZZ_PRINT=1 shows why an input was refused (checking seeds by hand).
    static const bool print = std::getenv("SEMEXP_FUZZ_PRINT") != nullptr;
    if (print) std::fprintf(stderr, "refused: %s\n", e.what());
  }
}

}  // namespace semexp::fuzz
