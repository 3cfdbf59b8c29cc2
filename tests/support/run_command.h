#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "tests/support/temp_dir.h"

namespace semexp::testing {

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

// Runs a semexp executable from the build's bin/ with a shell-quoted argument string.
inline CommandResult RunStage(const std::string& exe, const std::string& args) {
  TempDir capture;
  const std::string cmd = std::string(SEMEXP_BIN_DIR) + "/" + exe + " " + args + " >" +
                          (capture / "out").string() + " 2>" + (capture / "err").string() +
                          " </dev/null";
  const int status = std::system(cmd.c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = ReadText(capture / "out");
  r.err = ReadText(capture / "err");
  return r;
}

inline int CountLines(const std::string& text) {
  int n = 0;
  for (char c : text) n += c == '\n' ? 1 : 0;
  return n;
}

}  // namespace semexp::testing
