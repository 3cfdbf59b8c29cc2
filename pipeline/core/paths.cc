#include "pipeline/core/paths.h"

#include <cstdlib>

namespace semexp {

std::filesystem::path DataDir() {
  if (const char* env = std::getenv("SEMEXP_DATA_DIR"); env != nullptr && *env != '\0') {
    return env;
  }
  return SEMEXP_SOURCE_DATA_DIR;
}

std::filesystem::path ThreeJsDir() {
  if (const char* env = std::getenv("SEMEXP_THREE_JS_DIR"); env != nullptr && *env != '\0') {
    return env;
  }
  return "/usr/share/javascript/three";
}

}  // namespace semexp
