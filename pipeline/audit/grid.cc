#include "pipeline/audit/grid.h"

#include <cmath>

namespace semexp::audit {

std::string VoxelKey::Text() const {
  return std::to_string(x) + "," + std::to_string(y) + "," + std::to_string(z);
}

std::optional<VoxelKey> MapGrid::KeyOf(const Eigen::Vector3d& p_W) const {
  // OctoMap multiplies by the inverse resolution (not a division): the same rounding as its own.
  const double factor = 1.0 / resolution_;
  int key[3];
  for (int a = 0; a < 3; ++a) {
    const double scaled = std::floor(factor * p_W[a]);
    if (!(scaled >= -kKeyOffset && scaled < kKeyOffset)) return std::nullopt;  // NaN too
    key[a] = static_cast<int>(scaled) + kKeyOffset;
  }
  return VoxelKey{key[0], key[1], key[2]};
}

Eigen::Vector3d MapGrid::Centre(const VoxelKey& key) const {
  return {(static_cast<double>(key.x - kKeyOffset) + 0.5) * resolution_,
          (static_cast<double>(key.y - kKeyOffset) + 0.5) * resolution_,
          (static_cast<double>(key.z - kKeyOffset) + 0.5) * resolution_};
}

}  // namespace semexp::audit
