#include "pipeline/core/paths.h"

#include <cstdlib>

namespace semexp {

std::filesystem::path DataDir() {
  if (const char* env = std::getenv("SEMEXP_DATA_DIR"); env != nullptr && *env != '\0') {
    return env;
  }
  return SEMEXP_SOURCE_DATA_DIR;
}

}  // namespace semexp
