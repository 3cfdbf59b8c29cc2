#pragma once

#include <pthread.h>

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <string>

namespace semexp::app {

namespace fs = std::filesystem;

// While a stage runs, SIGTERM, SIGINT and SIGHUP (scancel, Ctrl-C, a closed terminal) end it
// cleanly: they are blocked in every thread and taken by a thread of this guard, which marks
// the stage run 'interrupted' in run.db (naming the signal), removes what this process was
// staging below the run directory (.NAME.tmp-<pid>), and ends the process with 128 + signal.
// Published outputs stay as they were, as after any failure. Construct it before the stage
// starts threads (they inherit the blocked signals); the destructor restores the signal mask.
class TerminationGuard {
 public:
  // `program` (e.g. semexp-fuse) prefixes the line it prints on stderr.
  TerminationGuard(std::string program, fs::path run_dir, fs::path db_file, int64_t stage_run_id);
  ~TerminationGuard();
  TerminationGuard(const TerminationGuard&) = delete;
  TerminationGuard& operator=(const TerminationGuard&) = delete;

 private:
  static void* Wait(void* self);
  void Terminate(int signal);

  std::string program_;
  fs::path run_dir_;
  fs::path db_file_;
  int64_t stage_run_id_;
  sigset_t signals_{};
  sigset_t previous_{};
  std::atomic<bool> stopping_{false};
  std::atomic<bool> terminating_{false};
  pthread_t thread_{};
  bool started_ = false;
};

}  // namespace semexp::app
