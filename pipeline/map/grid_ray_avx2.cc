#include "pipeline/map/grid_ray_avx2.h"

#include <algorithm>
#include <cstdlib>
#include <limits>

#if defined(__x86_64__)
#include <immintrin.h>

namespace semexp::map {
namespace {

constexpr int kLanes = 4;

// SetUpGridRay's arithmetic, four rays at a time: the per-frame terms once, then per ray the same
// float and double operations, lane by lane (the square root and the nine divisions of each ray
// are where a scalar set-up spends its time).
class FourRaySetUp {
 public:
  __attribute__((target("avx2"))) FourRaySetUp(const SemanticOcTree& tree, const KeyGrid& grid,
                                                const octomap::point3d& origin,
                                                const octomap::OcTreeKey& key_origin)
      : grid_(grid), origin_(origin), origin_cell_(grid.Cell(key_origin, 2)) {
    const double resolution = tree.getResolution();
    resolution_ = _mm256_set1_pd(resolution);
    resolution_factor_ = _mm256_set1_pd(1.0 / resolution);  // OcTreeBaseImpl's
    for (unsigned i = 0; i < 3; ++i) {
      // (border - origin) for a step of +1 and of -1, as SetUpGridRay forms it.
      const double centre = tree.keyToCoord(key_origin[i]);
      const double plus = centre + static_cast<float>(1 * resolution * 0.5);
      const double minus = centre + static_cast<float>(-1 * resolution * 0.5);
      numerator_plus_[i] = _mm256_set1_pd(plus - origin(i));
      numerator_minus_[i] = _mm256_set1_pd(minus - origin(i));
    }
  }

  // Sets up ends[0..count), count <= 4: results and keys as SetUpGridRay gives them; the rays
  // with cells to step through are appended to `out`. Returns how many were appended.
  __attribute__((target("avx2"))) size_t SetUp(const octomap::point3d* ends, size_t count,
                                               GridRay* results, octomap::OcTreeKey* keys,
                                               GridRayState* out) const {
    alignas(16) float end[3][kLanes];
    for (size_t l = 0; l < kLanes; ++l) {
      const octomap::point3d& e = l < count ? ends[l] : origin_;
      for (unsigned a = 0; a < 3; ++a) end[a][l] = e(a);
    }
    alignas(16) int32_t key[3][kLanes];
    __m128 direction[3];
    for (unsigned a = 0; a < 3; ++a) {
      const __m128 p = _mm_load_ps(end[a]);
      // coordToKeyChecked: (int) floor(resolution_factor * coordinate) + tree_max_val.
      const __m256d scaled = _mm256_floor_pd(_mm256_mul_pd(resolution_factor_, _mm256_cvtps_pd(p)));
      _mm_store_si128(reinterpret_cast<__m128i*>(key[a]),
                      _mm_add_epi32(_mm256_cvttpd_epi32(scaled), _mm_set1_epi32(kTreeMaxVal)));
      direction[a] = _mm_sub_ps(p, _mm_set1_ps(origin_(a)));
    }
    // point3d::norm(): the squared length in float, its square root in double, then as float.
    const __m128 norm_sq =
        _mm_add_ps(_mm_add_ps(_mm_mul_ps(direction[0], direction[0]),
                              _mm_mul_ps(direction[1], direction[1])),
                   _mm_mul_ps(direction[2], direction[2]));
    const __m128 length = _mm256_cvtpd_ps(_mm256_sqrt_pd(_mm256_cvtps_pd(norm_sq)));
    alignas(32) double t_max[3][kLanes];
    alignas(32) double t_delta[3][kLanes];
    alignas(32) double sign[3][kLanes];
    const __m256d zero = _mm256_setzero_pd();
    const __m256d sign_mask = _mm256_set1_pd(-0.0);
    for (unsigned a = 0; a < 3; ++a) {
      const __m256d d = _mm256_cvtps_pd(_mm_div_ps(direction[a], length));
      const __m256d forward = _mm256_cmp_pd(d, zero, _CMP_GT_OQ);
      const __m256d backward = _mm256_cmp_pd(d, zero, _CMP_LT_OQ);
      const __m256d moving = _mm256_or_pd(forward, backward);
      const __m256d numerator = _mm256_blendv_pd(numerator_minus_[a], numerator_plus_[a], forward);
      const __m256d never = _mm256_set1_pd(std::numeric_limits<double>::max());
      _mm256_store_pd(t_max[a], _mm256_blendv_pd(never, _mm256_div_pd(numerator, d), moving));
      _mm256_store_pd(t_delta[a],
                      _mm256_blendv_pd(never,
                                       _mm256_div_pd(resolution_, _mm256_andnot_pd(sign_mask, d)),
                                       moving));
      _mm256_store_pd(sign[a], _mm256_sub_pd(_mm256_and_pd(forward, _mm256_set1_pd(1.0)),
                                             _mm256_and_pd(backward, _mm256_set1_pd(1.0))));
    }
    alignas(16) float limit[kLanes];
    _mm_store_ps(limit, length);
    size_t appended = 0;
    for (size_t l = 0; l < count; ++l) {
      GridRayState& ray = out[appended];
      results[l] = Finish(key, t_max, t_delta, sign, limit, l, keys[l], ray);
      if (results[l] == GridRay::kTraced && ray.cell != ray.cell_end) ++appended;
    }
    return appended;
  }

 private:
  static constexpr int32_t kTreeMaxVal = 32768;  // OctoMap's tree_max_val at depth 16

  // Lane l's result, end key and (when traced) state, in SetUpGridRay's order of checks.
  GridRay Finish(const int32_t (&key)[3][kLanes], const double (&t_max)[3][kLanes],
                 const double (&t_delta)[3][kLanes], const double (&sign)[3][kLanes],
                 const float (&limit)[kLanes], size_t l, octomap::OcTreeKey& key_end,
                 GridRayState& ray) const {
    for (unsigned a = 0; a < 3; ++a) {
      if (static_cast<uint32_t>(key[a][l]) >= 2U * kTreeMaxVal) return GridRay::kOutsideTree;
      key_end[a] = static_cast<octomap::key_type>(key[a][l]);
    }
    ray.cell = origin_cell_;
    ray.cell_end = grid_.Cell(key_end, 2);
    if (ray.cell < 0 || ray.cell_end < 0) return GridRay::kOutsideGrid;
    if (ray.cell == ray.cell_end) return GridRay::kTraced;
    ray.limit = limit[l];
    int64_t offset[3];
    for (unsigned a = 0; a < 3; ++a) {
      ray.t_max[a] = t_max[a][l];
      ray.t_delta[a] = t_delta[a][l];
      offset[a] = static_cast<int64_t>(sign[a][l]) * grid_.stride[a];
    }
    ray.offsets[0] = ray.offsets[1] = offset[2];
    ray.offsets[2] = offset[1];
    ray.offsets[3] = offset[0];
    return GridRay::kTraced;
  }

  const KeyGrid& grid_;
  octomap::point3d origin_;
  int64_t origin_cell_;
  __m256d resolution_;
  __m256d resolution_factor_;
  __m256d numerator_plus_[3];
  __m256d numerator_minus_[3];
};

// The four lanes' DDA state, kept in registers (the struct is only a name for them once
// inlined); a ray enters lane l by blends under a mask, without a round trip through memory.
struct LaneRegisters {
  __m256d tx, ty, tz;  // TraceRay's t_max per axis
  __m256d dx, dy, dz;  // t_delta per axis
  __m256d limit;       // the ray's length
  __m256i step_x, step_y, step_z;  // cell steps
  __m256i cell, cell_end;

  __attribute__((target("avx2"), always_inline)) inline void Enter(int lane,
                                                                   const GridRayState& ray) {
    const __m256i mi = _mm256_cmpeq_epi64(_mm256_set_epi64x(3, 2, 1, 0), _mm256_set1_epi64x(lane));
    const __m256d m = _mm256_castsi256_pd(mi);
    tx = _mm256_blendv_pd(tx, _mm256_set1_pd(ray.t_max[0]), m);
    ty = _mm256_blendv_pd(ty, _mm256_set1_pd(ray.t_max[1]), m);
    tz = _mm256_blendv_pd(tz, _mm256_set1_pd(ray.t_max[2]), m);
    dx = _mm256_blendv_pd(dx, _mm256_set1_pd(ray.t_delta[0]), m);
    dy = _mm256_blendv_pd(dy, _mm256_set1_pd(ray.t_delta[1]), m);
    dz = _mm256_blendv_pd(dz, _mm256_set1_pd(ray.t_delta[2]), m);
    limit = _mm256_blendv_pd(limit, _mm256_set1_pd(ray.limit), m);
    // GridRayState::offsets: z, z, y, x.
    step_x = _mm256_blendv_epi8(step_x, _mm256_set1_epi64x(ray.offsets[3]), mi);
    step_y = _mm256_blendv_epi8(step_y, _mm256_set1_epi64x(ray.offsets[2]), mi);
    step_z = _mm256_blendv_epi8(step_z, _mm256_set1_epi64x(ray.offsets[0]), mi);
    cell = _mm256_blendv_epi8(cell, _mm256_set1_epi64x(ray.cell), mi);
    cell_end = _mm256_blendv_epi8(cell_end, _mm256_set1_epi64x(ray.cell_end), mi);
  }
};

}  // namespace

bool HasAvx2() {
  static const bool has = __builtin_cpu_supports("avx2") != 0;
  return has;
}

// Not "fma": the compiler must not contract the DDA's additions (none are products, but the
// set-up's arithmetic is inlined here too and must stay exactly SetUpGridRay's).
__attribute__((target("avx2"))) void MarkRaysInGridAvx2(
    const SemanticOcTree& tree, const KeyGrid& grid, const octomap::point3d& origin,
    const octomap::OcTreeKey& key_origin, const octomap::point3d* ends, size_t n,
    GridRay* results, octomap::OcTreeKey* keys, uint8_t* marks, int64_t spare) {
  // Rays are set up a batch at a time, apart from the stepping: each set-up is a chain of a
  // square root and divisions, and independent chains side by side overlap in the core.
  constexpr size_t kBatch = 128;
  GridRayState batch[kBatch];
  size_t batch_size = 0;
  size_t batch_next = 0;
  size_t next = 0;  // the first ray not yet set up
  const FourRaySetUp set_up(tree, grid, origin, key_origin);
  auto refill = [&] {
    batch_size = 0;
    batch_next = 0;
    while (next < n && batch_size + kLanes <= kBatch) {
      const size_t count = std::min<size_t>(kLanes, n - next);
      batch_size += set_up.SetUp(ends + next, count, results + next, keys + next,
                                 batch + batch_size);
      next += count;
    }
    for (size_t b = 0; b < batch_size; ++b) marks[batch[b].cell] = 1;
    return batch_size > 0;
  };
  // The next ray with cells to step through, or nullptr when none is left.
  auto take = [&]() -> const GridRayState* {
    if (batch_next == batch_size && !refill()) return nullptr;
    return &batch[batch_next++];
  };
  // An idle lane, all zero: every step takes z by 0 and stays at its end, so it is always
  // finished.
  const GridRayState idle{};

  LaneRegisters r{};
  bool live[kLanes];  // the lane holds a ray
  int active = 0;
  for (int lane = 0; lane < kLanes; ++lane) {
    const GridRayState* ray = take();
    live[lane] = ray != nullptr;
    active += live[lane] ? 1 : 0;
    r.Enter(lane, live[lane] ? *ray : idle);
  }
  const __m256i spare_cell = _mm256_set1_epi64x(spare);
  while (active > 0) {
    // StepGridRay's choice per lane: x if r.tx < r.ty, else y; then z unless that one is < r.tz.
    const __m256d x_first = _mm256_cmp_pd(r.tx, r.ty, _CMP_LT_OS);
    const __m256d not_z = _mm256_cmp_pd(_mm256_min_pd(r.tx, r.ty), r.tz, _CMP_LT_OS);
    const __m256d take_x = _mm256_and_pd(x_first, not_z);
    const __m256d take_y = _mm256_andnot_pd(x_first, not_z);
    r.tx = _mm256_blendv_pd(r.tx, _mm256_add_pd(r.tx, r.dx), take_x);
    r.ty = _mm256_blendv_pd(r.ty, _mm256_add_pd(r.ty, r.dy), take_y);
    r.tz = _mm256_blendv_pd(_mm256_add_pd(r.tz, r.dz), r.tz, not_z);
    const __m256i step = _mm256_or_si256(
        _mm256_or_si256(_mm256_and_si256(_mm256_castpd_si256(take_x), r.step_x),
                        _mm256_and_si256(_mm256_castpd_si256(take_y), r.step_y)),
        _mm256_andnot_si256(_mm256_castpd_si256(not_z), r.step_z));
    r.cell = _mm256_add_epi64(r.cell, step);
    const __m256d past =
        _mm256_cmp_pd(_mm256_min_pd(_mm256_min_pd(r.tx, r.ty), r.tz), r.limit, _CMP_GT_OS);
    const __m256i finished =
        _mm256_or_si256(_mm256_cmpeq_epi64(r.cell, r.cell_end), _mm256_castpd_si256(past));
    // A finished lane does not mark its r.cell (StepGridRay's breaks): it writes the spare byte.
    const __m256i mark = _mm256_blendv_epi8(r.cell, spare_cell, finished);
    const __m128i low = _mm256_castsi256_si128(mark);
    const __m128i high = _mm256_extracti128_si256(mark, 1);
    marks[_mm_cvtsi128_si64(low)] = 1;
    marks[_mm_extract_epi64(low, 1)] = 1;
    marks[_mm_cvtsi128_si64(high)] = 1;
    marks[_mm_extract_epi64(high, 1)] = 1;
    const int done = _mm256_movemask_pd(_mm256_castsi256_pd(finished));
    if (done == 0) continue;
    // Refill the finished lanes, or idle them when no ray is left.
    for (int lane = 0; lane < kLanes; ++lane) {
      if ((done >> lane & 1) == 0 || !live[lane]) continue;
      const GridRayState* ray = take();
      if (ray == nullptr) {
        live[lane] = false;
        --active;
        r.Enter(lane, idle);
      } else {
        r.Enter(lane, *ray);
      }
    }
  }
}

}  // namespace semexp::map
#else  // no AVX2 on this architecture: the integrator uses TraceRaysInGrid

namespace semexp::map {

bool HasAvx2() { return false; }

void MarkRaysInGridAvx2(const SemanticOcTree&, const KeyGrid&, const octomap::point3d&,
                        const octomap::OcTreeKey&, const octomap::point3d*, size_t, GridRay*,
                        octomap::OcTreeKey*, uint8_t*, int64_t) {
  std::abort();  // HasAvx2() is false: never called
}

}  // namespace semexp::map
#endif
