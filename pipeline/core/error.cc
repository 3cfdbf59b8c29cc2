#include "pipeline/core/error.h"

#include <utility>

namespace semexp {
namespace {

std::string Compose(const std::string& file, const std::string& field, const std::string& message) {
  std::string line;
  if (!file.empty()) line += file + ": ";
  if (!field.empty()) line += field + ": ";
  line += message;
  // One line: a message must never break the "one-line error" contract.
  for (char& c : line) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return line;
}

}  // namespace

Error::Error(std::string file, std::string field, std::string message, ExitCode code)
    : std::runtime_error(Compose(file, field, message)),
      file_(std::move(file)),
      field_(std::move(field)),
      message_(std::move(message)),
      code_(code) {}

}  // namespace semexp
