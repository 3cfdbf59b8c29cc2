# Metrics of map states against the world (DESIGN §5): coverage, voxel types, objects, accuracy.
add_library(semexp_metrics STATIC voxel_counts.cc)
target_link_libraries(semexp_metrics PUBLIC semexp_map semexp_world)
semexp_warnings(semexp_metrics)
