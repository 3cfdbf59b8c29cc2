#pragma once

// OctoMap's key header uses uint16_t and size_t without including their headers.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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

namespace semexp::map {

// A dense cube of cells addressed by voxel key: cell = Σ_a (key[a] - base[a]) · stride[a].
struct KeyGrid {
  int base[3] = {0, 0, 0};  // key of cell (0, 0, 0)
  int side = 0;             // cells per axis
  int64_t stride[3] = {0, 0, 1};

  // Cell index of `key`, or -1 when it lies fewer than `margin` cells inside the cube.
  int64_t Cell(const octomap::OcTreeKey& key, int margin = 0) const {
    int64_t cell = 0;
    for (unsigned a = 0; a < 3; ++a) {
      const int i = static_cast<int>(key[a]) - base[a];
      if (i < margin || i >= side - margin) return -1;
      cell += i * stride[a];
    }
    return cell;
  }
};

enum class GridRay {
  kTraced,       // visited
  kOutsideTree,  // an end outside the tree: nothing visited (TraceRay returns false)
  kOutsideGrid,  // an end too near the grid's edge: nothing visited, use TraceRay
};

// TraceRay for hot loops: the same voxels in the same order, as cells of `grid`. `key_origin` is
// the origin's key (coordToKeyChecked, once per frame); the end's key goes to `key_end`. The
// arithmetic is TraceRay's (so the keys are OctoMap's), the loop branch-free in its axis choice
// (the order of axes along a ray is too irregular to predict) and it compares one cell index
// instead of three key components. A DDA step never leaves the box of its two end voxels by more
// than one voxel (rounding), so ends kept two cells inside the grid keep every visit inside it.
template <typename Tree, typename Visit>
GridRay TraceRayInGrid(const Tree& tree, const KeyGrid& grid, const octomap::point3d& origin,
                       const octomap::OcTreeKey& key_origin, const octomap::point3d& end,
                       octomap::OcTreeKey& key_end, Visit&& visit) {
  if (!tree.coordToKeyChecked(end, key_end)) return GridRay::kOutsideTree;
  const int64_t cell_origin = grid.Cell(key_origin, 2);
  const int64_t cell_end = grid.Cell(key_end, 2);
  if (cell_origin < 0 || cell_end < 0) return GridRay::kOutsideGrid;
  if (cell_origin == cell_end) return GridRay::kTraced;
  visit(cell_origin);

  octomap::point3d direction = end - origin;
  const auto length = static_cast<float>(direction.norm());
  direction /= length;
  const double resolution = tree.getResolution();
  double t_max[3];
  double t_delta[3];
  int64_t offset[3];
  for (unsigned i = 0; i < 3; ++i) {
    const int step = direction(i) > 0.0 ? 1 : (direction(i) < 0.0 ? -1 : 0);
    offset[i] = step * grid.stride[i];
    if (step != 0) {
      double border = tree.keyToCoord(key_origin[i]);
      border += static_cast<float>(step * resolution * 0.5);
      t_max[i] = (border - origin(i)) / direction(i);
      t_delta[i] = resolution / std::fabs(direction(i));
    } else {
      t_max[i] = std::numeric_limits<double>::max();
      t_delta[i] = std::numeric_limits<double>::max();
    }
  }
  // The visitor lives in a local: a byte store through it could otherwise alias the loop state.
  std::decay_t<Visit> v(visit);
  int64_t cell = cell_origin;
#if defined(__SSE2__)
  // SSE2 (every x86-64): the axis choice as compare masks (minsd/cmpltsd are exactly `<`), so the
  // only branches are the two exits, taken once per ray.
  __m128d tx = _mm_set_sd(t_max[0]), ty = _mm_set_sd(t_max[1]), tz = _mm_set_sd(t_max[2]);
  const __m128d dx = _mm_set_sd(t_delta[0]), dy = _mm_set_sd(t_delta[1]);
  const __m128d dz = _mm_set_sd(t_delta[2]);
  const __m128d limit = _mm_set_sd(static_cast<double>(length));
  // By (tx < ty) + 2 (min(tx, ty) < tz): z, z, y, x.
  const int64_t offsets[4] = {offset[2], offset[2], offset[1], offset[0]};
  while (true) {
    const __m128d x_first = _mm_cmplt_sd(tx, ty);
    const __m128d not_z = _mm_cmplt_sd(_mm_min_sd(tx, ty), tz);
    const int choice = _mm_movemask_pd(x_first) & 1;
    cell += offsets[choice | ((_mm_movemask_pd(not_z) & 1) << 1)];
    // Select (t + d) or t by mask: the additions run beside the compares, off the critical path.
    const __m128d ax = _mm_and_pd(x_first, not_z);
    const __m128d ay = _mm_andnot_pd(x_first, not_z);
    tx = _mm_or_pd(_mm_and_pd(ax, _mm_add_sd(tx, dx)), _mm_andnot_pd(ax, tx));
    ty = _mm_or_pd(_mm_and_pd(ay, _mm_add_sd(ty, dy)), _mm_andnot_pd(ay, ty));
    tz = _mm_or_pd(_mm_andnot_pd(not_z, _mm_add_sd(tz, dz)), _mm_and_pd(not_z, tz));
    if (cell == cell_end) break;
    if (_mm_comigt_sd(_mm_min_sd(_mm_min_sd(tx, ty), tz), limit)) break;
    v(cell);
  }
#else
  double tx = t_max[0], ty = t_max[1], tz = t_max[2];
  const double dx = t_delta[0], dy = t_delta[1], dz = t_delta[2];
  const double limit = length;
  while (true) {
    // TraceRay's choice: x if tx < ty, else y; then z unless that one is < tz.
    const bool x_first = tx < ty;
    const double t01 = x_first ? tx : ty;
    const bool az = !(t01 < tz);
    const bool ax = !az && x_first;
    const bool ay = !az && !x_first;
    cell += ax ? offset[0] : (ay ? offset[1] : offset[2]);
    tx += ax ? dx : 0.0;
    ty += ay ? dy : 0.0;
    tz += az ? dz : 0.0;
    if (cell == cell_end) break;
    const double t_xy = tx < ty ? tx : ty;
    if ((t_xy < tz ? t_xy : tz) > limit) break;
    v(cell);
  }
#endif
  return GridRay::kTraced;
}

}  // namespace semexp::map
