#include "pipeline/core/progress.h"

#include <unistd.h>

#include <cstdio>

#include "pipeline/core/error.h"

namespace semexp {

ProgressMode ParseProgressMode(const std::string& text) {
  if (text == "auto") return ProgressMode::kAuto;
  if (text == "always") return ProgressMode::kAlways;
  if (text == "never") return ProgressMode::kNever;
  throw UsageError("--progress", "expected auto, always or never, got '" + text + "'");
}

Progress::Progress(std::string label, size_t total, ProgressMode mode)
    : label_(std::move(label)),
      total_(total),
      enabled_(mode == ProgressMode::kAlways ||
               (mode == ProgressMode::kAuto && ::isatty(STDERR_FILENO) == 1)),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

Progress::~Progress() { Done(); }

void Progress::Tick(size_t n) {
  done_ += n;
  Draw(done_ >= total_);
}

void Progress::Done() {
  if (finished_) return;
  finished_ = true;
  if (!enabled_) return;
  if (drawn_ != done_) Draw(true);  // the final state, unless Tick() just drew it
  std::fputc('\n', stderr);
}

void Progress::Draw(bool force) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (!force && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  drawn_ = done_;
  constexpr int kWidth = 30;
  const double fraction = total_ == 0 ? 1.0 : static_cast<double>(done_) / total_;
  const int filled = static_cast<int>(fraction * kWidth);
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  std::string bar(static_cast<size_t>(filled), '#');
  bar.resize(kWidth, '.');
  std::fprintf(stderr, "\r%s [%s] %zu/%zu %.1fs", label_.c_str(), bar.c_str(), done_, total_,
               elapsed);
  std::fflush(stderr);
}

}  // namespace semexp
