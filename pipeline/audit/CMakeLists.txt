# Per-voxel label histories from run.db (semexp-audit, schemas/audit.md): one voxel's updates,
# label flips, one object's surface voxels. flips.h is also the report stage's entry point.
add_library(semexp_audit STATIC
  grid.cc text.cc history.cc voxel.cc flips.cc truth.cc object.cc history_plot.cc)
target_link_libraries(semexp_audit
  PUBLIC semexp_app semexp_db semexp_io semexp_stage_map_record semexp_metrics semexp_world semexp_plot
  PRIVATE nlohmann_json::nlohmann_json)
semexp_warnings(semexp_audit)
