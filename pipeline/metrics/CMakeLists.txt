# Metrics of map states against the world (definitions: schemas/options.md): coverage, voxel types, objects,
# label accuracy, IoU.
add_library(semexp_metrics STATIC voxel_counts.cc voxel_shape.cc ground_truth.cc map_metrics.cc)
target_link_libraries(semexp_metrics PUBLIC semexp_map semexp_world)
semexp_warnings(semexp_metrics)
