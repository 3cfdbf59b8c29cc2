semexp_test(test_planner
            SOURCES view_test.cc gains_test.cc utility_test.cc agreement_test.cc threads_test.cc
                    raycast_timing_test.cc dense_map_test.cc
                    persistent_test.cc rrt_test.cc
            LIBS semexp_planner semexp_io)
target_include_directories(test_planner PRIVATE ${PROJECT_SOURCE_DIR})
