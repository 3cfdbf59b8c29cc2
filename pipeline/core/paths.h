#pragma once

#include <filesystem>

namespace semexp {

// The data directory (label sets, worlds, noise models): $SEMEXP_DATA_DIR if set, else the
// source tree's data/ that the build was configured from.
std::filesystem::path DataDir();

// Debian's three.js (libjs-three: three.min.js, examples/js/controls/OrbitControls.js), which the
// report's map viewer copies: $SEMEXP_THREE_JS_DIR if set, else /usr/share/javascript/three.
std::filesystem::path ThreeJsDir();

}  // namespace semexp
