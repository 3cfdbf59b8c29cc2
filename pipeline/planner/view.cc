#include "pipeline/planner/view.h"

#include <cmath>
#include <numbers>

#include "pipeline/core/error.h"

namespace semexp::planner {

void ViewModel::Check() const {
  if (!(hfov_deg > 0 && hfov_deg < 180))
    throw UsageError("--hfov-view", "expected (0, 180) degrees");
  if (!(vfov_deg > 0 && vfov_deg < 180))
    throw UsageError("--vfov-view", "expected (0, 180) degrees");
  if (!(range > 0 && std::isfinite(range))) throw UsageError("--gain-range", "expected > 0 m");
  if (!(plane_margin >= 0 && std::isfinite(plane_margin))) {
    throw UsageError("--plane-margin", "expected >= 0 m");
  }
}

Frustum::Frustum(const ViewModel& model, const View& view)
    : cos_yaw_(std::cos(view.yaw)),
      sin_yaw_(std::sin(view.yaw)),
      margin_(model.plane_margin),
      range2_(model.range * model.range) {
  const double half_h = model.hfov_deg * std::numbers::pi / 360.0;
  const double half_v = model.vfov_deg * std::numbers::pi / 360.0;
  sin_h_ = std::sin(half_h);
  cos_h_ = std::cos(half_h);
  sin_v_ = std::sin(half_v);
  cos_v_ = std::cos(half_v);
}

void ReadVoxel(const map::SemanticOcTree& tree, const map::SemanticOcTreeNode* node,
               VisibleVoxel& voxel) {
  if (node == nullptr) {
    voxel.state = VoxelState::kUnknown;
    voxel.p_occ = 0.5F;
    voxel.label = 0;
    voxel.confidence = 0;
    voxel.visits = 0;
    return;
  }
  voxel.state = tree.isNodeOccupied(node) ? VoxelState::kOccupied : VoxelState::kFree;
  voxel.p_occ = static_cast<float>(node->getOccupancy());
  voxel.label = node->label;
  voxel.confidence = node->confidence;
  voxel.visits = node->visits;
}

}  // namespace semexp::planner
