#include "pipeline/stages/map_record.h"

#include "pipeline/app/recorded_options.h"
#include "pipeline/stages/explore_options.h"
#include "pipeline/stages/fuse.h"

namespace semexp::stages {

std::optional<MapRecord> RecordedMap(db::Database& database, const std::filesystem::path& run_dir) {
  std::optional<MapRecord> found;
  if (const auto fuse = app::RecordedOptionsJson(database, "fuse")) {
    const FuseOptions options = RecordedFuseOptions(database, run_dir);
    found = MapRecord{"fuse", fuse->stage_run_id, options.integrator, options.published};
  }
  if (const auto explore = app::RecordedOptionsJson(database, "explore")) {
    if (found && found->stage_run_id > explore->stage_run_id) return found;
    const ExploreOptions options = RecordedExploreOptions(database, run_dir);
    // An explore after the last fuse that did not publish its map leaves that fuse's map/ in place.
    if (options.publish_map) {
      found = MapRecord{"explore", explore->stage_run_id, options.PublishedIntegrator(),
                        options.published};
    }
  }
  return found;
}

}  // namespace semexp::stages
