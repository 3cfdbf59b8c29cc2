#pragma once

#include <chrono>
#include <cstddef>
#include <string>

namespace semexp {

// When a progress bar is drawn (the common --progress option).
enum class ProgressMode { kAuto, kAlways, kNever };

ProgressMode ParseProgressMode(const std::string& text);  // "auto" | "always" | "never"

// A progress bar on stderr for long loops: drawn only when stderr is a terminal (kAuto) or when
// forced (kAlways), so logs and tests stay clean. Redraws at most ~10 times a second.
class Progress {
 public:
  Progress(std::string label, size_t total, ProgressMode mode);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void Tick(size_t n = 1);
  void Done();

 private:
  void Draw(bool force);

  std::string label_;
  size_t total_;
  size_t done_ = 0;
  size_t drawn_ = static_cast<size_t>(-1);  // done_ at the last draw
  bool enabled_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace semexp
