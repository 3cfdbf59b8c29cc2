semexp_test(test_planner
            SOURCES view_test.cc gains_test.cc utility_test.cc agreement_test.cc
            LIBS "$<LINK_LIBRARY:WHOLE_ARCHIVE,semexp_map>" semexp_planner)
target_include_directories(test_planner PRIVATE ${PROJECT_SOURCE_DIR})
# semexp_planner brings semexp_map in plainly as well: link it whole-archive once.
set_property(TARGET test_planner PROPERTY LINK_LIBRARY_OVERRIDE_semexp_map WHOLE_ARCHIVE)
