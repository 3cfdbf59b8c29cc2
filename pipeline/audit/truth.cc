#include "pipeline/audit/truth.h"

#include "pipeline/core/error.h"
#include "pipeline/io/run_layout.h"
#include "pipeline/metrics/ground_truth.h"

namespace semexp::audit {

std::unique_ptr<world::World> LoadRunWorld(const std::string& option,
                                           const std::filesystem::path& run_dir,
                                           const std::string& label_set) {
  const std::filesystem::path path =
      option.empty() ? io::RunLayout(run_dir).world() : std::filesystem::path(option);
  if (option.empty() && !std::filesystem::exists(path)) return nullptr;
  auto world = std::make_unique<world::World>(world::LoadWorld(path));
  Require(world->label_set == label_set, path.string(), "label_set",
          "expected the flight's label set " + label_set + ", got " + world->label_set);
  return world;
}

VoxelTruth TruthAt(const world::World& world, const MapGrid& grid, const VoxelKey& key) {
  VoxelTruth truth;
  const metrics::VoxelGrid box = metrics::VoxelGrid::Of(world.bounds, grid.resolution());
  const int k[3] = {key.x, key.y, key.z};
  truth.in_bounds = true;
  for (int a = 0; a < 3; ++a) {
    truth.in_bounds = truth.in_bounds && k[a] >= box.first[a] && k[a] < box.first[a] + box.count[a];
  }
  if (!truth.in_bounds) return truth;  // BuildGroundTruth knows nothing outside its grid
  const Eigen::Vector3d centre = grid.Centre(key);
  for (const world::Object& object : world.objects) {
    if (metrics::IsSurfaceVoxel(object, centre, grid.resolution())) {
      truth.surface_of.push_back(&object);
    }
  }
  if (truth.surface_of.empty()) {
    const int instance = world.ObjectAt(centre);
    if (instance > 0) truth.inside = &world.objects[static_cast<size_t>(instance - 1)];
  }
  return truth;
}

}  // namespace semexp::audit
