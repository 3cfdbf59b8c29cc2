#pragma once

// OctoMap's key header uses uint16_t and size_t without including their headers.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>  // octomap/OcTreeKey.h uses std::vector without including it

#include <octomap/OcTreeKey.h>
#include <octomap/octomap_types.h>

namespace semexp::map {

// The voxels a ray from `origin` to `end` passes through before the voxel of `end`, visited in
// order: Amanatides & Woo's 3D DDA with exactly the arithmetic of OctoMap's
// OcTreeBaseImpl::computeRayKeys (float points, double t-values), so that our free space equals
// stock insertPointCloud's key for key. `tree` supplies coordToKeyChecked/keyToCoord. Visits
// nothing and returns false when either end lies outside the tree.
template <typename Tree, typename Visit>
bool TraceRay(const Tree& tree, const octomap::point3d& origin, const octomap::point3d& end,
              Visit&& visit) {
  octomap::OcTreeKey key_origin;
  octomap::OcTreeKey key_end;
  if (!tree.coordToKeyChecked(origin, key_origin) || !tree.coordToKeyChecked(end, key_end)) {
    return false;
  }
  if (key_origin == key_end) return true;
  visit(key_origin);

  octomap::point3d direction = end - origin;
  const auto length = static_cast<float>(direction.norm());
  direction /= length;

  const double resolution = tree.getResolution();
  int step[3];
  double t_max[3];
  double t_delta[3];
  octomap::OcTreeKey key = key_origin;
  for (unsigned i = 0; i < 3; ++i) {
    step[i] = direction(i) > 0.0 ? 1 : (direction(i) < 0.0 ? -1 : 0);
    if (step[i] != 0) {
      double border = tree.keyToCoord(key[i]);
      border += static_cast<float>(step[i] * resolution * 0.5);
      t_max[i] = (border - origin(i)) / direction(i);
      t_delta[i] = resolution / std::fabs(direction(i));
    } else {
      t_max[i] = std::numeric_limits<double>::max();
      t_delta[i] = std::numeric_limits<double>::max();
    }
  }
  while (true) {
    unsigned dim = 0;
    if (t_max[0] < t_max[1]) {
      dim = t_max[0] < t_max[2] ? 0 : 2;
    } else {
      dim = t_max[1] < t_max[2] ? 1 : 2;
    }
    key[dim] = static_cast<octomap::key_type>(key[dim] + step[dim]);
    t_max[dim] += t_delta[dim];
    if (key == key_end) break;
    // Past the end's distance without meeting its voxel (rounding): stop, as OctoMap does.
    if (std::min(std::min(t_max[0], t_max[1]), t_max[2]) > length) break;
    visit(key);
  }
  return true;
}

}  // namespace semexp::map
