# The planner (schemas/utilities.md): views and their visible voxels (exhaustive reference and
# fast raycast evaluators), the utilities, and the receding-horizon RRT.
add_library(semexp_planner STATIC
  dense_map.cc exhaustive.cc gains.cc raycast.cc rrt.cc utility.cc view.cc visibility.cc)
target_link_libraries(semexp_planner PUBLIC semexp_map semexp_world)
semexp_warnings(semexp_planner)
