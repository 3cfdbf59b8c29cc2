#include "pipeline/app/termination.h"

#include <signal.h>
#include <unistd.h>

#include <cstring>  // sigabbrev_np
#include <iostream>
#include <string>
#include <system_error>
#include <vector>

#include "pipeline/core/fs.h"
#include "pipeline/db/stage_run.h"

namespace semexp::app {

namespace {

// Wakes the waiting thread when the stage ends normally.
constexpr int kStopSignal = SIGUSR2;

// This process's staging files and directories below `dir` (not .tmp-<pid>.old: a publish in
// progress keeps the previous output there). Each is renamed first, so the stage's threads,
// still running, can no longer write into it, then removed; rounds repeat until none is left.
void RemoveOwnStaging(const fs::path& dir) {
  for (int round = 0; round < 20; ++round) {
    std::vector<fs::path> staged;
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(dir, ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
      if (IsOwnStagingName(it->path().filename().string())) {
        staged.push_back(it->path());
        it.disable_recursion_pending();
      }
    }
    if (staged.empty()) return;
    for (const fs::path& path : staged) {
      fs::path trash = path;
      trash += ".removed";  // a staging name of no process: never read, skipped by listings
      std::error_code renamed;
      fs::rename(path, trash, renamed);
      std::error_code ignored;
      fs::remove_all(renamed ? path : trash, ignored);
    }
  }
}

}  // namespace

TerminationGuard::TerminationGuard(std::string program, fs::path run_dir, fs::path db_file,
                                   int64_t stage_run_id)
    : program_(std::move(program)),
      run_dir_(std::move(run_dir)),
      db_file_(std::move(db_file)),
      stage_run_id_(stage_run_id) {
  sigemptyset(&signals_);
  for (const int s : {SIGTERM, SIGINT, SIGHUP, kStopSignal}) sigaddset(&signals_, s);
  pthread_sigmask(SIG_BLOCK, &signals_, &previous_);
  started_ = pthread_create(&thread_, nullptr, &TerminationGuard::Wait, this) == 0;
}

TerminationGuard::~TerminationGuard() {
  // The stage unwinding because its outputs were removed under it: the guard's thread ends
  // the process; do not let this thread record or print a failure first.
  while (terminating_) pause();
  if (started_) {
    stopping_ = true;
    pthread_kill(thread_, kStopSignal);
    pthread_join(thread_, nullptr);
  }
  // A stop signal sent to the process (not the thread) would still be pending: drop it.
  sigset_t pending;
  sigpending(&pending);
  if (sigismember(&pending, kStopSignal)) {
    sigset_t stop;
    sigemptyset(&stop);
    sigaddset(&stop, kStopSignal);
    int taken = 0;
    sigwait(&stop, &taken);
  }
  pthread_sigmask(SIG_SETMASK, &previous_, nullptr);
}

void* TerminationGuard::Wait(void* self) {
  auto* guard = static_cast<TerminationGuard*>(self);
  for (;;) {
    int signal = 0;
    if (sigwait(&guard->signals_, &signal) != 0) continue;
    if (signal == kStopSignal) {
      if (guard->stopping_) return nullptr;
      continue;
    }
    guard->Terminate(signal);
  }
}

void TerminationGuard::Terminate(int signal) {
  terminating_ = true;
  const std::string reason =
      "terminated by signal " + std::to_string(signal) + " (SIG" + sigabbrev_np(signal) + ")";
  try {
    db::MarkRunInterrupted(db_file_, stage_run_id_, reason);
  } catch (const std::exception& e) {
    std::cerr << program_ << ": " << reason << "; could not record it: " << e.what() << "\n";
  }
  RemoveOwnStaging(run_dir_);
  std::cerr << program_ << ": error: " << reason << " (work in progress removed)\n";
  _exit(128 + signal);
}

}  // namespace semexp::app
