#include "pipeline/io/run_layout.h"

#include <algorithm>
#include <array>
#include <cstdio>

namespace semexp::io {

std::string MapLayout::SnapshotName(int iteration) {
  std::array<char, 32> name{};
  std::snprintf(name.data(), name.size(), "iter_%04d.ot", iteration);
  return name.data();
}

std::optional<int> MapLayout::SnapshotIteration(const std::string& name) {
  if (name.size() != 12 || !name.starts_with("iter_") || !name.ends_with(".ot")) {
    return std::nullopt;
  }
  const std::string digits = name.substr(5, 4);
  if (!std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return std::nullopt;
  }
  return std::stoi(digits);
}

}  // namespace semexp::io
