#include "pipeline/planner/exhaustive.h"

#include <algorithm>

#include "pipeline/map/ray.h"
#include "pipeline/planner/dense_map.h"

namespace semexp::planner {

VisibleSet VisibleExhaustive(const map::SemanticOcTree& tree, const world::Aabb& bounds_W,
                             const ViewModel& model, const View& view) {
  VisibleSet out;
  const KeyBox inside = BoundsKeys(tree, bounds_W);
  if (inside.empty || !bounds_W.Contains(view.position_W)) return out;

  // The cube around the view, in keys, clipped to the voxels inside the box.
  int lo[3];
  int hi[3];
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::max<int>(tree.coordToKey(view.position_W[a] - model.range), inside.min[a]);
    hi[a] = std::min<int>(tree.coordToKey(view.position_W[a] + model.range), inside.max[a]);
  }
  const Frustum frustum(model, view);
  const octomap::point3d origin(static_cast<float>(view.position_W.x()),
                                static_cast<float>(view.position_W.y()),
                                static_cast<float>(view.position_W.z()));
  // Keys are visited in lexicographic order, so the result needs no sorting.
  for (int x = lo[0]; x <= hi[0]; ++x) {
    for (int y = lo[1]; y <= hi[1]; ++y) {
      for (int z = lo[2]; z <= hi[2]; ++z) {
        const octomap::OcTreeKey key(static_cast<octomap::key_type>(x),
                                     static_cast<octomap::key_type>(y),
                                     static_cast<octomap::key_type>(z));
        const octomap::point3d centre = tree.keyToCoord(key);
        const Eigen::Vector3d centre_W(tree.keyToCoord(key[0]), tree.keyToCoord(key[1]),
                                       tree.keyToCoord(key[2]));
        if (!frustum.Contains(centre_W - view.position_W)) continue;
        bool blocked = false;
        double p_vis = 1;
        map::TraceRay(tree, origin, centre, [&](const octomap::OcTreeKey& k) {
          if (blocked) return;
          VisibleVoxel before;
          ReadVoxel(tree, tree.search(k), before);
          if (before.state == VoxelState::kOccupied) {
            blocked = true;
          } else {
            p_vis *= 1.0 - before.p_occ;
          }
        });
        if (blocked) continue;
        VisibleVoxel voxel;
        voxel.key = key;
        ReadVoxel(tree, tree.search(key), voxel);
        voxel.p_vis = static_cast<float>(p_vis);
        out.voxels.push_back(voxel);
      }
    }
  }
  return out;
}

}  // namespace semexp::planner
