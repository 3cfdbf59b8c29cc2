#pragma once

// OctoMap's key header uses uint16_t, size_t and std::vector without including their headers.
#include <cstddef>
#include <cstdint>
#include <vector>

#include <octomap/OcTreeKey.h>

#include <Eigen/Core>
#include <cmath>

#include "pipeline/map/semantic_octree.h"

namespace semexp::planner {

// A candidate viewpoint (schemas/utilities.md): position in the world frame W (z up) and heading `yaw`
// (radians about world z); pitch and roll are 0, so the camera looks along (cos yaw, sin yaw, 0).
struct View {
  Eigen::Vector3d position_W = Eigen::Vector3d::Zero();
  double yaw = 0;
};

// The camera model the gain is evaluated with (defaults = the paper and the authors' code).
struct ViewModel {
  double hfov_deg = 60;     // horizontal field of view (degrees)
  double vfov_deg = 45;     // vertical field of view (degrees)
  double range = 5;         // gain range (m): voxel centres farther than this are not seen
  double plane_margin = 0;  // a centre must lie this far (m) inside each side plane; the
                            // authors' code used 0.70711 x resolution
  void Check() const;       // throws UsageError naming the option
};

// The frustum of one view: 4 side planes through the view position (no near plane) and the
// range sphere. Contains() takes a direction d_W = voxel centre - view position.
class Frustum {
 public:
  Frustum(const ViewModel& model, const View& view);

  bool Contains(const Eigen::Vector3d& d_W) const {
    // Body frame B: x forward, y left, z up (yaw only).
    const double x = cos_yaw_ * d_W.x() + sin_yaw_ * d_W.y();
    const double y = -sin_yaw_ * d_W.x() + cos_yaw_ * d_W.y();
    const double z = d_W.z();
    return x > 0 && x * sin_h_ - std::abs(y) * cos_h_ >= margin_ &&
           x * sin_v_ - std::abs(z) * cos_v_ >= margin_ && d_W.squaredNorm() <= range2_;
  }

 private:
  double cos_yaw_, sin_yaw_;
  double sin_h_, cos_h_;  // of half the HFOV: inward normals of the left/right planes
  double sin_v_, cos_v_;  // of half the VFOV: top/bottom planes
  double margin_;
  double range2_;
};

enum class VoxelState : uint8_t { kUnknown, kFree, kOccupied };

// One voxel seen from a view, with what the utilities need.
struct VisibleVoxel {
  octomap::OcTreeKey key;
  VoxelState state = VoxelState::kUnknown;
  float p_occ = 0.5F;  // occupancy probability; 0.5 when unknown
  uint8_t label = 0;   // class id + 1; 0 = unlabelled (always 0 when unknown)
  float confidence = 0;
  uint16_t visits = 0;
  float p_vis = 1;  // Π (1 - P_occ) over the voxels before it on its ray (unknown: 0.5)
};

// The voxels a view sees: deduplicated, sorted by key (lexicographic in key[0], key[1], key[2]).
struct VisibleSet {
  std::vector<VisibleVoxel> voxels;
  size_t size() const { return voxels.size(); }
};

// Lexicographic key order of VisibleSet.
inline bool KeyLess(const octomap::OcTreeKey& a, const octomap::OcTreeKey& b) {
  if (a[0] != b[0]) return a[0] < b[0];
  if (a[1] != b[1]) return a[1] < b[1];
  return a[2] < b[2];
}

// Fills state, p_occ and the semantic fields of `voxel` from `node` (nullptr = unknown).
void ReadVoxel(const map::SemanticOcTree& tree, const map::SemanticOcTreeNode* node,
               VisibleVoxel& voxel);

}  // namespace semexp::planner
