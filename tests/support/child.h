#pragma once

// A stage executable as a child process the test can watch and signal (kill -9 tests), or run
// under a file-size limit (disk full): what std::system cannot do.

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace semexp::testing {

// Starts build/bin/`exe` with `args`; stdout and stderr go to `out` and `err`. With
// `file_size_limit`, RLIMIT_FSIZE is set in the child and SIGXFSZ ignored, so a write past the
// limit fails with EFBIG as on a full disk instead of killing the process.
inline pid_t Spawn(const std::string& exe, const std::vector<std::string>& args,
                   const std::filesystem::path& out, const std::filesystem::path& err,
                   std::optional<rlim_t> file_size_limit = std::nullopt) {
  const std::string path = std::string(SEMEXP_BIN_DIR) + "/" + exe;
  std::vector<std::string> argv_storage = {path};
  argv_storage.insert(argv_storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  // Child: only async-signal-safe calls until exec.
  const int in_fd = ::open("/dev/null", O_RDONLY);
  const int out_fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const int err_fd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (in_fd < 0 || out_fd < 0 || err_fd < 0) ::_exit(125);
  ::dup2(in_fd, 0);
  ::dup2(out_fd, 1);
  ::dup2(err_fd, 2);
  if (file_size_limit) {
    ::signal(SIGXFSZ, SIG_IGN);  // ignored dispositions survive exec
    const rlimit limit{*file_size_limit, *file_size_limit};
    if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) ::_exit(126);
  }
  ::execv(path.c_str(), argv.data());
  ::_exit(127);
}

// Waits for `pid`: its exit code, or -N when signal N ended it.
inline int WaitExit(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1000;
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return -WTERMSIG(status);
  return -1000;
}

// Whether `pid` (a child) has ended, without waiting; reaps it when so.
inline bool Ended(pid_t pid, int* code) {
  int status = 0;
  const pid_t r = ::waitpid(pid, &status, WNOHANG);
  if (r == 0) return false;
  if (code != nullptr) *code = WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
  return true;
}

}  // namespace semexp::testing
