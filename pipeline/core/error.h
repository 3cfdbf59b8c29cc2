#pragma once

#include <stdexcept>
#include <string>

namespace semexp {

// Exit codes shared by every stage (docs/architecture.md).
enum class ExitCode : int {
  kOk = 0,      // done
  kFailed = 1,  // bad input data, I/O
  kUsage = 2,   // bad usage or options
};

// An error that says where it was found: the file, the field (or line, frame, key) and what was
// expected. what() is the one-line message a stage prints: "FILE: FIELD: MESSAGE".
class Error : public std::runtime_error {
 public:
  Error(std::string file, std::string field, std::string message,
        ExitCode code = ExitCode::kFailed);

  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }
  const std::string& message() const { return message_; }
  ExitCode code() const { return code_; }

 private:
  std::string file_;
  std::string field_;
  std::string message_;
  ExitCode code_;
};

// Bad usage or options (exit code 2). `field` names the option.
class UsageError : public Error {
 public:
  UsageError(std::string field, std::string message)
      : Error("", std::move(field), std::move(message), ExitCode::kUsage) {}
};

// Throws Error(file, field, message) when `condition` is false.
inline void Require(bool condition, const std::string& file, const std::string& field,
                    const std::string& message) {
  if (!condition) throw Error(file, field, message);
}

}  // namespace semexp
