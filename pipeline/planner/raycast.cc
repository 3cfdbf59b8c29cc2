#include "pipeline/planner/raycast.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "pipeline/core/error.h"

namespace semexp::planner {

// What one query shares across its rays.
struct RaycastEvaluator::Query {
  Eigen::Vector3d origin_W;
  double cos_yaw;
  double sin_yaw;
  Frustum frustum;
  int origin_cell[3];
};

namespace {

// Distance on the image plane from (u, v) to the rectangle [-tu, tu] x [-tv, tv].
double DistanceToRect(double u, double v, double tu, double tv) {
  const double du = std::max(0.0, std::abs(u) - tu);
  const double dv = std::max(0.0, std::abs(v) - tv);
  return std::hypot(du, dv);
}

}  // namespace

void RaycastOptions::Check() const {
  if (!(spacing > 0 && spacing <= 0.7)) {
    throw UsageError("--ray-spacing",
                     "expected (0, 0.7] voxels: above 1/sqrt(2) rays can miss voxels");
  }
  if (levels < 1 || levels > 8) throw UsageError("--ray-levels", "expected 1 to 8");
}

RaycastMap::RaycastMap(const map::SemanticOcTree& tree, const world::Aabb& bounds_W)
    : bounds_W_(bounds_W),
      resolution_(tree.getResolution()),
      map_(tree, Grow(BoundsKeys(tree, bounds_W), 1)) {
  if (map_.num_cells() == 0) return;
  const KeyBox inside = BoundsKeys(tree, bounds_W);
  const KeyBox& box = map_.box();
  for (int a = 0; a < 3; ++a) {
    dims_[a] = map_.size(a);
    inside_lo_[a] = inside.min[a] - box.min[a];
    inside_hi_[a] = inside.max[a] - box.min[a];
    centre_W_[a].resize(static_cast<size_t>(dims_[a]));
    for (int i = 0; i < dims_[a]; ++i) {
      centre_W_[a][static_cast<size_t>(i)] =
          tree.keyToCoord(static_cast<octomap::key_type>(box.min[a] + i));
    }
  }
  stride_[2] = 1;
  stride_[1] = dims_[2];
  stride_[0] = static_cast<ptrdiff_t>(dims_[1]) * dims_[2];
  keep_.resize(map_.num_cells());
  for (size_t i = 0; i < keep_.size(); ++i) keep_[i] = Keep(map_.at(i));
}

void RaycastMap::Update(const map::SemanticOcTree& tree,
                        const std::vector<map::NodeChange>& changes) {
  if (keep_.empty()) return;
  refreshed_.clear();
  map_.Update(tree, changes, &refreshed_);
  for (const KeyBox& keys : refreshed_) {
    for (int x = keys.min[0]; x <= keys.max[0]; ++x) {
      for (int y = keys.min[1]; y <= keys.max[1]; ++y) {
        const size_t first = map_.Index(octomap::OcTreeKey(
            static_cast<octomap::key_type>(x), static_cast<octomap::key_type>(y), keys.min[2]));
        const size_t last = first + (keys.max[2] - keys.min[2]);
        for (size_t i = first; i <= last; ++i) keep_[i] = Keep(map_.at(i));
      }
    }
  }
}

RaycastEvaluator::RaycastEvaluator(const map::SemanticOcTree& tree, const world::Aabb& bounds_W,
                                   const ViewModel& model, const RaycastOptions& options)
    : owned_(std::make_unique<RaycastMap>(tree, bounds_W)), map_(owned_.get()), model_(model) {
  Init(options);
}

RaycastEvaluator::RaycastEvaluator(const RaycastMap& map, const ViewModel& model,
                                   const RaycastOptions& options)
    : map_(&map), model_(model) {
  Init(options);
}

void RaycastEvaluator::Update(const map::SemanticOcTree& tree,
                              const std::vector<map::NodeChange>& changes) {
  if (!owned_) throw std::logic_error("RaycastEvaluator::Update on a shared map");
  owned_->Update(tree, changes);
}

void RaycastEvaluator::Init(const RaycastOptions& options) {
  const ViewModel& model = model_;
  model.Check();
  options.Check();
  if (map_->empty()) return;
  const double resolution = map_->resolution();
  trace_.resize(map_->dense_map().num_cells());
  for (int a = 0; a < 3; ++a) rel_[a].resize(static_cast<size_t>(map_->dims_[a]));
  hit_bits_.assign((trace_.size() + 63) / 64, 0);

  // Grids: the finest has d·δ = spacing·res at the full range; each coarser one doubles δ and
  // halves its reach, down to a reach of about 4 voxels.
  const double delta_fine = options.spacing * resolution / model.range;
  const double tan_h = std::tan(model.hfov_deg * std::numbers::pi / 360.0);
  const double tan_v = std::tan(model.vfov_deg * std::numbers::pi / 360.0);
  const int max_levels =
      1 + std::max(0, static_cast<int>(std::floor(std::log2(model.range / (4 * resolution)))));
  const int num_levels = std::min(options.levels, max_levels);
  const double delta_coarse = delta_fine * std::ldexp(1.0, num_levels - 1);
  // Coarsest grid: 2m points per axis at (j - m + 1/2) δ; m so that every finer grid, whose
  // outermost point lies δ_ℓ/2 inside m·δ_coarse, still spans the frustum.
  const int m_u = static_cast<int>(std::ceil(tan_h / delta_coarse + 0.5));
  const int m_v = static_cast<int>(std::ceil(tan_v / delta_coarse + 0.5));
  for (int level = 0; level < num_levels; ++level) {
    Grid grid;
    grid.delta = delta_coarse * std::ldexp(1.0, -level);
    grid.t_end = model.range * std::ldexp(1.0, level - (num_levels - 1));
    // A point of the frustum is at most δ/√2 from its nearest grid point (1.001: rounding).
    const double reach = 1.001 * grid.delta / std::sqrt(2.0);
    grid.n_u = 2 * m_u << level;
    grid.n_v = 2 * m_v << level;
    grid.first_id = level == 0 ? 0
                               : levels_.back().first_id +
                                     static_cast<uint32_t>(levels_.back().n_u * levels_.back().n_v);
    for (int j = 0; j < grid.n_v; ++j) {
      for (int i = 0; i < grid.n_u; ++i) {
        const double u = (i - grid.n_u / 2 + 0.5) * grid.delta;
        const double v = (j - grid.n_v / 2 + 0.5) * grid.delta;
        grid.dirs_B.push_back(Eigen::Vector3d(1.0, u, v).normalized());
        // A ray farther than δ/√2 from the frustum is nobody's nearest, nor are its children.
        grid.needed.push_back(DistanceToRect(u, v, tan_h, tan_v) <= reach ? 1 : 0);
      }
    }
    levels_.push_back(std::move(grid));
  }
}

size_t RaycastEvaluator::num_rays() const {
  if (levels_.empty()) return 0;
  const std::vector<uint8_t>& needed = levels_.back().needed;
  return static_cast<size_t>(std::count(needed.begin(), needed.end(), 1));
}

VisibleSet RaycastEvaluator::Visible(const View& view) const {
  VisibleSet out;
  Visible(view, out);
  return out;
}

void RaycastEvaluator::Visible(const View& view, VisibleSet& out) const {
  out.voxels.clear();
  const RaycastMap& m = *map_;
  if (trace_.empty() || !m.bounds_W_.Contains(view.position_W)) return;

  if (++stamp_ == 0) {  // wrapped: forget all stamps
    for (TraceCell& t : trace_) t.stamp = 0;
    stamp_ = 1;
  }
  hit_lo_ = hit_bits_.size();
  hit_hi_ = 0;

  Query q{view.position_W, std::cos(view.yaw), std::sin(view.yaw), Frustum(model_, view), {}};
  const KeyBox& box = m.map_.box();
  for (int a = 0; a < 3; ++a) {
    // The view's cell as OctoMap's coordToKey finds it; inside the copy since the view is in the
    // box.
    const double key = std::floor((1.0 / m.resolution_) * view.position_W[a]) + 32768.0;
    q.origin_cell[a] =
        std::clamp(static_cast<int>(key) - static_cast<int>(box.min[a]), 0, m.dims_[a] - 1);
    for (int i = 0; i < m.dims_[a]; ++i) {
      rel_[a][static_cast<size_t>(i)] =
          m.centre_W_[a][static_cast<size_t>(i)] - view.position_W[a];
    }
  }
  const Grid& coarse = levels_.front();
  for (int iv = 0; iv < coarse.n_v; ++iv) {
    for (int iu = 0; iu < coarse.n_u; ++iu) {
      if (coarse.needed[static_cast<size_t>(iv * coarse.n_u + iu)] != 0) {
        TraceTree(q, 0, iu, iv, 0.0, 1.0);
      }
    }
  }

  // Counted cells in index order, which is key order; the index is decomposed incrementally.
  if (hit_lo_ > hit_hi_) return;
  const ptrdiff_t row = m.dims_[2];
  ptrdiff_t row_base = 0;
  int x = 0;
  int y = 0;
  for (size_t w = hit_lo_; w <= hit_hi_; ++w) {
    uint64_t bits = hit_bits_[w];
    hit_bits_[w] = 0;
    while (bits != 0) {
      const auto index =
          static_cast<ptrdiff_t>(w * 64 + static_cast<size_t>(std::countr_zero(bits)));
      bits &= bits - 1;
      while (index >= row_base + row) {
        row_base += row;
        if (++y == m.dims_[1]) {
          y = 0;
          ++x;
        }
      }
      const auto i = static_cast<size_t>(index);
      const DenseMap::Cell& cell = m.map_.at(i);
      VisibleVoxel& v = out.voxels.emplace_back();
      v.key = octomap::OcTreeKey(static_cast<octomap::key_type>(box.min[0] + x),
                                 static_cast<octomap::key_type>(box.min[1] + y),
                                 static_cast<octomap::key_type>(box.min[2] + (index - row_base)));
      v.state = cell.state;
      v.p_occ = cell.p_occ;
      v.label = cell.label;
      v.confidence = cell.confidence;
      v.visits = cell.visits;
      v.p_vis = trace_[i].p_vis;
    }
  }
}

void RaycastEvaluator::TraceTree(const Query& q, int level, int iu, int iv, double t_start,
                                 double p_vis) const {
  const Grid& grid = levels_[static_cast<size_t>(level)];
  const Eigen::Vector3d& r_B = grid.dirs_B[static_cast<size_t>(iv * grid.n_u + iu)];
  const Eigen::Vector3d dir_W(q.cos_yaw * r_B.x() - q.sin_yaw * r_B.y(),
                              q.sin_yaw * r_B.x() + q.cos_yaw * r_B.y(), r_B.z());
  const uint32_t ray = grid.first_id + static_cast<uint32_t>(iv * grid.n_u + iu);
  if (!Segment(q, dir_W, ray, t_start, grid.t_end, p_vis)) return;
  if (level + 1 == num_levels()) return;
  const Grid& finer = levels_[static_cast<size_t>(level + 1)];
  for (int dv = 0; dv < 2; ++dv) {
    for (int du = 0; du < 2; ++du) {
      const int cu = 2 * iu + du;
      const int cv = 2 * iv + dv;
      if (finer.needed[static_cast<size_t>(cv * finer.n_u + cu)] != 0) {
        TraceTree(q, level + 1, cu, cv, grid.t_end, p_vis);
      }
    }
  }
}

uint32_t RaycastEvaluator::NearestRay(const Query& q, const Eigen::Vector3d& w_W) const {
  if (!q.frustum.Contains(w_W)) return kNoRay;
  const double x = q.cos_yaw * w_W.x() + q.sin_yaw * w_W.y();  // body frame
  const double y = -q.sin_yaw * w_W.x() + q.cos_yaw * w_W.y();
  const double d2 = w_W.squaredNorm();
  size_t level = 0;
  while (level + 1 < levels_.size() && levels_[level].t_end * levels_[level].t_end < d2) ++level;
  const Grid& grid = levels_[level];
  // Grid points sit at (j - n/2 + 1/2) δ: the nearest to u is floor(u / δ + n/2).
  const int iu =
      std::clamp(static_cast<int>(std::floor(y / x / grid.delta + grid.n_u / 2)), 0, grid.n_u - 1);
  const int iv = std::clamp(static_cast<int>(std::floor(w_W.z() / x / grid.delta + grid.n_v / 2)),
                            0, grid.n_v - 1);
  return grid.first_id + static_cast<uint32_t>(iv * grid.n_u + iu);
}

// Amanatides & Woo through the copy from distance t_start to the cell holding t_end, with
// TraceRay's face arithmetic and tie rule, so that a ray through voxel centres visits the keys the
// exhaustive evaluator's ray does. Returns false when the ray ends (occupied voxel, edge of the
// copy); otherwise p_vis is the product over the cells before the last one.
bool RaycastEvaluator::Segment(const Query& q, const Eigen::Vector3d& dir_W, uint32_t ray,
                               double t_start, double t_end, double& p_vis) const {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const RaycastMap& m = *map_;
  const KeyBox& box = m.map_.box();
  const double resolution = m.resolution_;
  // Everything the loop reads lives in locals: stores to the cells could otherwise alias members.
  const int dims[3] = {m.dims_[0], m.dims_[1], m.dims_[2]};
  const ptrdiff_t stride[3] = {m.stride_[0], m.stride_[1], m.stride_[2]};
  const int in_lo[3] = {m.inside_lo_[0], m.inside_lo_[1], m.inside_lo_[2]};
  const int in_hi[3] = {m.inside_hi_[0], m.inside_hi_[1], m.inside_hi_[2]};
  int i[3];
  int step[3];
  double t_max[3];
  double t_delta[3];
  for (int a = 0; a < 3; ++a) {
    if (t_start == 0) {
      i[a] = q.origin_cell[a];
    } else {
      const double p = q.origin_W[a] + t_start * dir_W[a];
      i[a] = static_cast<int>(std::floor((1.0 / resolution) * p) + 32768.0) - box.min[a];
      if (i[a] < 0 || i[a] >= dims[a]) return false;
    }
    const double d = dir_W[a];
    if (d == 0) {
      step[a] = 0;
      t_max[a] = kInf;
      t_delta[a] = kInf;
      continue;
    }
    step[a] = d > 0 ? 1 : -1;
    const double border =
        m.centre_W_[a][static_cast<size_t>(i[a])] + step[a] * resolution * 0.5;
    t_max[a] = (border - q.origin_W[a]) / d;
    t_delta[a] = resolution / std::abs(d);
  }
  const uint32_t stamp = stamp_;
  TraceCell* const cells = trace_.data();
  const float* const keeps = m.keep_.data();
  uint64_t* const bits = hit_bits_.data();
  size_t lo = hit_lo_;
  size_t hi = hit_hi_;
  // The loop-carried state stays in registers and the axis choice is branchless: the order of
  // axes along a ray is too irregular to predict, and a mispredicted step costs more than a step.
  double tx = t_max[0], ty = t_max[1], tz = t_max[2];
  const double dx = t_delta[0], dy = t_delta[1], dz = t_delta[2];
  int ix = i[0], iy = i[1], iz = i[2];
  const ptrdiff_t ox = step[0] * stride[0], oy = step[1] * stride[1], oz = step[2] * stride[2];
  const auto nx = static_cast<unsigned>(dims[0]);
  const auto ny = static_cast<unsigned>(dims[1]);
  const auto nz = static_cast<unsigned>(dims[2]);
  ptrdiff_t index = ix * stride[0] + iy * stride[1] + iz;
  double p = p_vis;
  bool open = true;
  while (true) {
    TraceCell& t = cells[index];
    if (t.stamp != stamp) {  // first visit this query: which ray decides the cell
      t.stamp = stamp;
      const bool in_box = ix >= in_lo[0] && ix <= in_hi[0] && iy >= in_lo[1] && iy <= in_hi[1] &&
                          iz >= in_lo[2] && iz <= in_hi[2];
      t.ray = in_box ? NearestRay(q, Eigen::Vector3d(rel_[0][static_cast<size_t>(ix)],
                                                     rel_[1][static_cast<size_t>(iy)],
                                                     rel_[2][static_cast<size_t>(iz)]))
                     : kNoRay;
    }
    if (t.ray == ray) {
      const auto u = static_cast<size_t>(index);
      bits[u >> 6] |= uint64_t{1} << (u & 63);
      lo = std::min(lo, u >> 6);
      hi = std::max(hi, u >> 6);
      t.p_vis = static_cast<float>(p);
    }
    const float keep = keeps[index];
    if (keep < 0) {  // occupied: seen, and nothing behind it
      open = false;
      break;
    }
    // TraceRay's choice: x if tx < ty, else y; then z unless that one is < tz.
    const bool x_first = tx < ty;
    const double t01 = x_first ? tx : ty;
    const bool az = !(t01 < tz);
    if ((az ? tz : t01) > t_end) break;  // this cell holds t_end: hand over to the finer grid
    const bool ax = !az && x_first;
    const bool ay = !az && !x_first;
    p *= keep;
    tx += ax ? dx : 0.0;
    ty += ay ? dy : 0.0;
    tz += az ? dz : 0.0;
    ix += ax ? step[0] : 0;
    iy += ay ? step[1] : 0;
    iz += az ? step[2] : 0;
    index += ax ? ox : (ay ? oy : oz);
    if ((static_cast<unsigned>(ix) >= nx) | (static_cast<unsigned>(iy) >= ny) |
        (static_cast<unsigned>(iz) >= nz)) {
      open = false;
      break;
    }
  }
  hit_lo_ = lo;
  hit_hi_ = hi;
  p_vis = p;
  return open;
}

}  // namespace semexp::planner
