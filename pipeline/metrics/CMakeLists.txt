# Metrics of map states against the world (DESIGN §5): coverage, voxel types, objects, accuracy.
add_library(semexp_metrics STATIC voxel_counts.cc ground_truth.cc map_metrics.cc)
target_link_libraries(semexp_metrics PUBLIC semexp_map semexp_world)
semexp_warnings(semexp_metrics)

# semexp-metrics's stage logic (re-fuses RUN/clouds, writes run.db and RUN/metrics/).
add_library(semexp_metrics_stage STATIC metrics_stage.cc)
target_link_libraries(semexp_metrics_stage
  PUBLIC semexp_metrics semexp_app semexp_cloud semexp_io semexp_fuse)
semexp_warnings(semexp_metrics_stage)
