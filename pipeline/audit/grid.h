#pragma once

#include <Eigen/Core>
#include <compare>
#include <optional>
#include <string>

namespace semexp::audit {

// An OctoMap voxel key at the tree's full depth (0..65535 per axis), as voxel_updates stores it
// in key_x, key_y, key_z.
struct VoxelKey {
  int x = 0;
  int y = 0;
  int z = 0;

  auto operator<=>(const VoxelKey&) const = default;
  // "KX,KY,KZ", the --key syntax.
  std::string Text() const;
};

// The map's voxel grid: OctoMap's key arithmetic at the resolution the run was fused with
// (OcTreeBaseImpl::coordToKeyChecked / keyToCoord at depth 16), without building a tree.
class MapGrid {
 public:
  static constexpr int kKeyOffset = 32768;  // OctoMap's tree_max_val at depth 16

  explicit MapGrid(double resolution) : resolution_(resolution) {}

  double resolution() const { return resolution_; }
  // The voxel holding p_W, or nullopt outside the tree's extent (±32768 voxels).
  std::optional<VoxelKey> KeyOf(const Eigen::Vector3d& p_W) const;
  // The voxel's centre in the world frame.
  Eigen::Vector3d Centre(const VoxelKey& key) const;

 private:
  double resolution_;
};

}  // namespace semexp::audit
