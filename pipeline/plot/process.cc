#include "pipeline/plot/process.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>

extern char** environ;

namespace semexp::plot {
namespace {

// Owns the spawn attributes and both pipe ends so every early return cleans up.
struct SpawnResources {
  posix_spawn_file_actions_t actions{};
  bool actions_ready = false;
  std::array<int, 2> pipe_fds = {-1, -1};

  ~SpawnResources() {
    if (actions_ready) posix_spawn_file_actions_destroy(&actions);
    for (int fd : pipe_fds) {
      if (fd >= 0) ::close(fd);
    }
  }
};

std::vector<std::string> Environment(const std::vector<std::pair<std::string, std::string>>& env) {
  std::vector<std::string> entries;
  for (char** e = environ; e != nullptr && *e != nullptr; ++e) {
    const std::string entry = *e;
    bool overridden = false;
    for (const auto& [name, value] : env) overridden |= entry.rfind(name + "=", 0) == 0;
    if (!overridden) entries.push_back(entry);
  }
  for (const auto& [name, value] : env) entries.push_back(name + "=" + value);
  return entries;
}

std::vector<char*> Pointers(std::vector<std::string>& strings) {
  std::vector<char*> pointers;
  for (std::string& s : strings) pointers.push_back(s.data());
  pointers.push_back(nullptr);
  return pointers;
}

}  // namespace

ProcessResult RunProcess(const std::vector<std::string>& argv, const std::filesystem::path& cwd,
                         const std::vector<std::pair<std::string, std::string>>& env) {
  ProcessResult result;
  SpawnResources res;
  if (::pipe2(res.pipe_fds.data(), O_CLOEXEC) != 0) {
    result.error = std::string("pipe: ") + std::strerror(errno);
    return result;
  }
  posix_spawn_file_actions_init(&res.actions);
  res.actions_ready = true;
  posix_spawn_file_actions_addopen(&res.actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&res.actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&res.actions, res.pipe_fds[1], 2);
  // glibc >= 2.29: the child changes directory itself, so our own cwd is never touched.
  posix_spawn_file_actions_addchdir_np(&res.actions, cwd.c_str());

  std::vector<std::string> args = argv;
  std::vector<std::string> environment = Environment(env);
  std::vector<char*> arg_ptrs = Pointers(args);
  std::vector<char*> env_ptrs = Pointers(environment);
  pid_t pid = 0;
  const int rc =
      posix_spawnp(&pid, arg_ptrs[0], &res.actions, nullptr, arg_ptrs.data(), env_ptrs.data());
  if (rc != 0) {
    result.error = std::strerror(rc);
    return result;
  }
  result.started = true;
  ::close(res.pipe_fds[1]);
  res.pipe_fds[1] = -1;

  std::array<char, 4096> buffer{};
  for (;;) {
    const ssize_t n = ::read(res.pipe_fds[0], buffer.data(), buffer.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    result.err.append(buffer.data(), static_cast<size_t>(n));
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      result.error = std::string("waitpid: ") + std::strerror(errno);
      return result;
    }
  }
  if (WIFEXITED(status)) {
    result.exit_code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    result.error = std::string("killed by signal ") + ::strsignal(WTERMSIG(status));
  }
  return result;
}

std::string FirstErrorLine(const std::string& err) {
  // gnuplot echoes the failing command and a caret before its `"FILE" line N: message`.
  std::string first;
  size_t start = 0;
  while (start < err.size()) {
    size_t end = err.find('\n', start);
    if (end == std::string::npos) end = err.size();
    const std::string line = err.substr(start, end - start);
    start = end + 1;
    if (line.find_first_not_of(" \t\r^") == std::string::npos) continue;
    const bool located =
        line.size() > 1 && line[0] == '"' && line.find("\" line ") != std::string::npos;
    if (located && line.find("warning:") == std::string::npos) return line;
    if (first.empty()) first = line;
  }
  return first;
}

}  // namespace semexp::plot
