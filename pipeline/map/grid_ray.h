#pragma once

// TraceRay for the integrator's hot loop: the same voxels, as cells of a dense grid, two rays at
// a time. See ray.h for the reference traversal these must equal.
#include <cstddef>
#include <cstdint>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "pipeline/map/ray.h"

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

// One ray's DDA state, set up with exactly TraceRay's arithmetic.
struct GridRayState {
  double t_max[3];
  double t_delta[3];
  int64_t offsets[4];  // cell step by (tx < ty) + 2 (min(tx, ty) < tz): z, z, y, x
  int64_t cell = 0;
  int64_t cell_end = 0;
  double limit = 0;  // the ray's length
};

// Sets up the ray from `origin` (key `key_origin`) to `end`; the end's key goes to `key_end`.
// kTraced with cell == cell_end: nothing to visit. A DDA step never leaves the box of its two end
// voxels by more than one voxel (rounding), so ends kept two cells inside the grid keep every
// visit inside it.
template <typename Tree>
GridRay SetUpGridRay(const Tree& tree, const KeyGrid& grid, const octomap::point3d& origin,
                     const octomap::OcTreeKey& key_origin, const octomap::point3d& end,
                     octomap::OcTreeKey& key_end, GridRayState& ray) {
  if (!tree.coordToKeyChecked(end, key_end)) return GridRay::kOutsideTree;
  ray.cell = grid.Cell(key_origin, 2);
  ray.cell_end = grid.Cell(key_end, 2);
  if (ray.cell < 0 || ray.cell_end < 0) return GridRay::kOutsideGrid;
  if (ray.cell == ray.cell_end) return GridRay::kTraced;

  octomap::point3d direction = end - origin;
  const auto length = static_cast<float>(direction.norm());
  direction /= length;
  ray.limit = length;
  const double resolution = tree.getResolution();
  int64_t offset[3];
  for (unsigned i = 0; i < 3; ++i) {
    const int step = direction(i) > 0.0 ? 1 : (direction(i) < 0.0 ? -1 : 0);
    offset[i] = step * grid.stride[i];
    if (step != 0) {
      double border = tree.keyToCoord(key_origin[i]);
      border += static_cast<float>(step * resolution * 0.5);
      ray.t_max[i] = (border - origin(i)) / direction(i);
      ray.t_delta[i] = resolution / std::fabs(direction(i));
    } else {
      ray.t_max[i] = std::numeric_limits<double>::max();
      ray.t_delta[i] = std::numeric_limits<double>::max();
    }
  }
  ray.offsets[0] = ray.offsets[1] = offset[2];
  ray.offsets[2] = offset[1];
  ray.offsets[3] = offset[0];
  return GridRay::kTraced;
}

// Runs a set-up ray to its end (the scalar loop). `visit(cell)` for every cell after the first.
template <typename Visit>
void StepGridRay(GridRayState& ray, Visit& visit) {
  double tx = ray.t_max[0], ty = ray.t_max[1], tz = ray.t_max[2];
  const double dx = ray.t_delta[0], dy = ray.t_delta[1], dz = ray.t_delta[2];
  int64_t cell = ray.cell;
  while (true) {
    // TraceRay's choice: x if tx < ty, else y; then z unless that one is < tz.
    const bool x_first = tx < ty;
    const bool not_z = (x_first ? tx : ty) < tz;
    cell += ray.offsets[static_cast<int>(x_first) | (static_cast<int>(not_z) << 1)];
    tx += x_first && not_z ? dx : 0.0;
    ty += !x_first && not_z ? dy : 0.0;
    tz += not_z ? 0.0 : dz;
    if (cell == ray.cell_end) break;
    const double t_xy = tx < ty ? tx : ty;
    if ((t_xy < tz ? t_xy : tz) > ray.limit) break;
    visit(cell);
  }
}

// TraceRay from `origin` to `end`, visiting cells of `grid` (one ray; tests and odd cases).
template <typename Tree, typename Visit>
GridRay TraceRayInGrid(const Tree& tree, const KeyGrid& grid, const octomap::point3d& origin,
                       const octomap::OcTreeKey& key_origin, const octomap::point3d& end,
                       octomap::OcTreeKey& key_end, Visit&& visit) {
  GridRayState ray;
  const GridRay result = SetUpGridRay(tree, grid, origin, key_origin, end, key_end, ray);
  if (result != GridRay::kTraced || ray.cell == ray.cell_end) return result;
  visit(ray.cell);
  StepGridRay(ray, visit);
  return GridRay::kTraced;
}

// TraceRay from `origin` to each of `ends[0..n)`: `visit(cell)` for every cell of every ray (rays
// interleaved: the order within a ray is TraceRay's, across rays unspecified), the result and end
// key of ray i in results[i], keys[i]. Two rays advance together in the two lanes of SSE2
// registers: one ray's steps are a chain of dependent compares and adds, two chains keep the core
// twice as busy; the axis choice is by compare masks (minpd/cmpltpd are exactly `<`), so the only
// branches are the exits, taken once per ray.
template <typename Tree, typename Visit>
void TraceRaysInGrid(const Tree& tree, const KeyGrid& grid, const octomap::point3d& origin,
                     const octomap::OcTreeKey& key_origin, const octomap::point3d* ends, size_t n,
                     GridRay* results, octomap::OcTreeKey* keys, Visit&& visit_in) {
  // The visitor lives in a local: a byte store through it could otherwise alias the loop state.
  auto visit = visit_in;
  size_t next = 0;
  // Sets up the next ray that has cells to step through into `ray`; false when none is left.
  auto take = [&](GridRayState& ray) {
    while (next < n) {
      const size_t i = next++;
      results[i] = SetUpGridRay(tree, grid, origin, key_origin, ends[i], keys[i], ray);
      if (results[i] != GridRay::kTraced || ray.cell == ray.cell_end) continue;
      visit(ray.cell);
      return true;
    }
    return false;
  };
#if defined(__SSE2__)
  GridRayState a;
  GridRayState b;
  if (!take(a)) return;
  if (!take(b)) {
    StepGridRay(a, visit);
    return;
  }
  // Lane 0: ray a, lane 1: ray b.
  __m128d tx = _mm_set_pd(b.t_max[0], a.t_max[0]);
  __m128d ty = _mm_set_pd(b.t_max[1], a.t_max[1]);
  __m128d tz = _mm_set_pd(b.t_max[2], a.t_max[2]);
  __m128d dx = _mm_set_pd(b.t_delta[0], a.t_delta[0]);
  __m128d dy = _mm_set_pd(b.t_delta[1], a.t_delta[1]);
  __m128d dz = _mm_set_pd(b.t_delta[2], a.t_delta[2]);
  __m128d limit = _mm_set_pd(b.limit, a.limit);
  int64_t cell_a = a.cell;
  int64_t cell_b = b.cell;
  while (true) {
    const __m128d x_first = _mm_cmplt_pd(tx, ty);
    const __m128d not_z = _mm_cmplt_pd(_mm_min_pd(tx, ty), tz);
    const int mx = _mm_movemask_pd(x_first);
    const int mz = _mm_movemask_pd(not_z);
    cell_a += a.offsets[(mx & 1) | ((mz & 1) << 1)];
    cell_b += b.offsets[(mx >> 1) | (mz & 2)];
    // Select (t + d) or t by mask: the additions run beside the compares.
    const __m128d ax = _mm_and_pd(x_first, not_z);
    const __m128d ay = _mm_andnot_pd(x_first, not_z);
    tx = _mm_or_pd(_mm_and_pd(ax, _mm_add_pd(tx, dx)), _mm_andnot_pd(ax, tx));
    ty = _mm_or_pd(_mm_and_pd(ay, _mm_add_pd(ty, dy)), _mm_andnot_pd(ay, ty));
    tz = _mm_or_pd(_mm_andnot_pd(not_z, _mm_add_pd(tz, dz)), _mm_and_pd(not_z, tz));
    const int past = _mm_movemask_pd(_mm_cmpgt_pd(_mm_min_pd(_mm_min_pd(tx, ty), tz), limit));
    const bool done_a = cell_a == a.cell_end || (past & 1) != 0;
    const bool done_b = cell_b == b.cell_end || (past & 2) != 0;
    if (!done_a) visit(cell_a);
    if (!done_b) visit(cell_b);
    if (done_a) {
      if (!take(a)) {
        // Finish b alone from its lane's state.
        _mm_storeh_pd(&b.t_max[0], tx);
        _mm_storeh_pd(&b.t_max[1], ty);
        _mm_storeh_pd(&b.t_max[2], tz);
        b.cell = cell_b;
        if (!done_b) StepGridRay(b, visit);
        return;
      }
      tx = _mm_loadl_pd(tx, &a.t_max[0]);
      ty = _mm_loadl_pd(ty, &a.t_max[1]);
      tz = _mm_loadl_pd(tz, &a.t_max[2]);
      dx = _mm_loadl_pd(dx, &a.t_delta[0]);
      dy = _mm_loadl_pd(dy, &a.t_delta[1]);
      dz = _mm_loadl_pd(dz, &a.t_delta[2]);
      limit = _mm_loadl_pd(limit, &a.limit);
      cell_a = a.cell;
    }
    if (done_b) {
      if (!take(b)) {
        _mm_storel_pd(&a.t_max[0], tx);
        _mm_storel_pd(&a.t_max[1], ty);
        _mm_storel_pd(&a.t_max[2], tz);
        a.cell = cell_a;
        StepGridRay(a, visit);
        return;
      }
      tx = _mm_loadh_pd(tx, &b.t_max[0]);
      ty = _mm_loadh_pd(ty, &b.t_max[1]);
      tz = _mm_loadh_pd(tz, &b.t_max[2]);
      dx = _mm_loadh_pd(dx, &b.t_delta[0]);
      dy = _mm_loadh_pd(dy, &b.t_delta[1]);
      dz = _mm_loadh_pd(dz, &b.t_delta[2]);
      limit = _mm_loadh_pd(limit, &b.limit);
      cell_b = b.cell;
    }
  }
#else
  GridRayState ray;
  while (take(ray)) StepGridRay(ray, visit);
#endif
}

}  // namespace semexp::map
