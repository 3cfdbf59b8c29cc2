#include "pipeline/metrics/ground_truth.h"

#include <cmath>

#include "pipeline/metrics/voxel_shape.h"

namespace semexp::metrics {
namespace {

constexpr int64_t kKeyOffset = 32768;  // OctoMap's tree_max_val at depth 16

bool Near(const world::Aabb& bounds, const Eigen::Vector3d& p, double margin) {
  return (p.array() >= bounds.min.array() - margin).all() &&
         (p.array() <= bounds.max.array() + margin).all();
}

bool InsideAny(const std::vector<ObjectSolid>& solids, const Eigen::Vector3d& p) {
  for (const ObjectSolid& solid : solids) {
    if (solid.Contains(p)) return true;
  }
  return false;
}

}  // namespace

VoxelGrid VoxelGrid::Of(const world::Aabb& box_W, double resolution) {
  VoxelGrid grid;
  grid.resolution = resolution;
  for (int a = 0; a < 3; ++a) {
    const int64_t lo = static_cast<int64_t>(std::ceil(box_W.min[a] / resolution - 0.5));
    const int64_t hi = static_cast<int64_t>(std::floor(box_W.max[a] / resolution - 0.5));
    grid.first[a] = lo + kKeyOffset;
    grid.count[a] = hi >= lo ? hi - lo + 1 : 0;
  }
  if (grid.size() == 0) grid.count[0] = grid.count[1] = grid.count[2] = 0;
  return grid;
}

int64_t VoxelGrid::Key(uint64_t i, int axis) const {
  const uint64_t nz = static_cast<uint64_t>(count[2]);
  const uint64_t ny = static_cast<uint64_t>(count[1]);
  const uint64_t index[3] = {i / (ny * nz), (i / nz) % ny, i % nz};
  return first[axis] + static_cast<int64_t>(index[axis]);
}

Eigen::Vector3d VoxelGrid::Centre(uint64_t i) const {
  Eigen::Vector3d c;
  for (int a = 0; a < 3; ++a) {
    c[a] = (static_cast<double>(Key(i, a) - kKeyOffset) + 0.5) * resolution;
  }
  return c;
}

bool IsSurfaceVoxel(const world::Object& object, const Eigen::Vector3d& centre_W,
                    double resolution) {
  return ObjectSolid(object).CubeCrossesSurface(centre_W,
                                                0.5 * resolution + GroundTruth::kSurfaceSlack);
}

GroundTruth BuildGroundTruth(const world::World& world, double resolution) {
  GroundTruth gt;
  gt.grid = VoxelGrid::Of(world.bounds, resolution);
  const std::vector<ObjectSolid> solids(world.objects.begin(), world.objects.end());
  gt.object_surface_voxels.assign(world.objects.size(), 0);
  const uint64_t n = gt.grid.size();
  gt.observable.assign(n, 1);
  gt.surface_begin.reserve(n + 1);
  gt.surface_begin.push_back(0);
  const double margin = resolution;  // > the grown cube's half edge, per axis
  for (uint64_t i = 0; i < n; ++i) {
    const Eigen::Vector3d c = gt.grid.Centre(i);
    for (uint32_t o = 0; o < world.objects.size(); ++o) {
      if (!Near(solids[o].bounds(), c, margin)) continue;
      if (solids[o].CubeCrossesSurface(c, 0.5 * resolution + GroundTruth::kSurfaceSlack)) {
        gt.surface_objects.push_back(o);
        ++gt.object_surface_voxels[o];
      }
    }
    gt.surface_begin.push_back(static_cast<uint32_t>(gt.surface_objects.size()));
    // Strictly inside the solids: centre and its 6 face neighbours.
    bool interior = InsideAny(solids, c);
    for (int a = 0; a < 3 && interior; ++a) {
      for (double s : {-resolution, resolution}) {
        Eigen::Vector3d q = c;
        q[a] += s;
        interior = interior && InsideAny(solids, q);
      }
    }
    if (interior) gt.observable[i] = 0;
    gt.observable_count += gt.observable[i];
  }
  return gt;
}

}  // namespace semexp::metrics
