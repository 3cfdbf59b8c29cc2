#pragma once

// Running gnuplot and fc-list without a shell (internal to semexp_plot).

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace semexp::plot {

struct ProcessResult {
  bool started = false;  // false: the program could not be run (not found, not executable)
  int exit_code = -1;    // exit status; -1 when killed by a signal
  std::string error;     // why it did not start (strerror), or the signal when killed
  std::string err;       // everything it wrote to stderr
};

// Runs argv[0] (searched on PATH) in `cwd` with the current environment plus `env` (NAME, value)
// overrides; stdin and stdout are /dev/null, stderr is captured. Waits for it to end.
ProcessResult RunProcess(const std::vector<std::string>& argv, const std::filesystem::path& cwd,
                         const std::vector<std::pair<std::string, std::string>>& env = {});

// The line of gnuplot's stderr that names the error (`"FILE" line N: ...`, not a warning), else
// its first non-empty line.
std::string FirstErrorLine(const std::string& err);

}  // namespace semexp::plot
