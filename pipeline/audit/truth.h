#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "pipeline/audit/grid.h"
#include "pipeline/world/world.h"

namespace semexp::audit {

// The ground-truth world of a run: `option` (--world) when given, else RUN/world.json when it
// exists (nullptr when it does not). Throws Error naming the world file when it is broken or its
// label set is not `label_set` (the flight's: class ids would not match).
std::unique_ptr<world::World> LoadRunWorld(const std::string& option,
                                           const std::filesystem::path& run_dir,
                                           const std::string& label_set);

// Ground truth of one voxel as semexp-metrics voxelises the world (metrics/ground_truth.h):
// the objects it is a surface voxel of, if its centre lies in the world's bounds grid.
struct VoxelTruth {
  bool in_bounds = false;                        // in the metrics grid of the world's bounds
  std::vector<const world::Object*> surface_of;  // objects with the voxel on their surface
  const world::Object* inside = nullptr;         // else the object whose solid holds its centre
};
VoxelTruth TruthAt(const world::World& world, const MapGrid& grid, const VoxelKey& key);

}  // namespace semexp::audit
