# One thin executable per stage: semexp-<stage>, linking semexp_app and the stage's modules.
function(semexp_stage name)
  if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/main.cc)
    return()
  endif()
  add_executable(semexp-${name} ${name}/main.cc)
  target_link_libraries(semexp-${name} PRIVATE semexp_app ${ARGN})
  semexp_warnings(semexp-${name})
endfunction()

semexp_stage(simulate semexp_sensor)
semexp_stage(segment semexp_segmentation)
semexp_stage(annotate semexp_cloud)
semexp_stage(fuse semexp_fuse)
semexp_stage(explore semexp_explore)
semexp_stage(replay semexp_explore)
semexp_stage(metrics semexp_metrics_stage)
semexp_stage(render semexp_render_stage)
semexp_stage(report semexp_report)
semexp_stage(experiment semexp_experiment)

# `semexp <stage> ...` dispatches to semexp-<stage>.
add_executable(semexp semexp/main.cc)
semexp_warnings(semexp)
