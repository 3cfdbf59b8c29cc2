# The planner (DESIGN §5): views and their visible voxels (exhaustive reference and fast raycast
# evaluators), utilities; issue 4 adds the RRT, the explore loop and replay to this target.
set(SEMEXP_PLANNER_SOURCES
  dense_map.cc
  exhaustive.cc
  raycast.cc
  utility.cc
  view.cc
  visibility.cc
)
add_library(semexp_planner STATIC ${SEMEXP_PLANNER_SOURCES})
target_link_libraries(semexp_planner PUBLIC semexp_map semexp_world)
semexp_warnings(semexp_planner)

# The receding-horizon RRT, and the closed exploration loop (semexp-explore, semexp-replay) on top
# of it, which also needs the sensor and the segmentation.
target_sources(semexp_planner PRIVATE rrt.cc)
add_library(semexp_explore STATIC explore.cc replay.cc)
target_link_libraries(semexp_explore PUBLIC semexp_planner semexp_sensor semexp_segmentation
                      CLI11::CLI11)
semexp_warnings(semexp_explore)
