#pragma once

#include <filesystem>

namespace semexp {

// The data directory (label sets, worlds, noise models): $SEMEXP_DATA_DIR if set, else the
// source tree's data/ that the build was configured from.
std::filesystem::path DataDir();

}  // namespace semexp
