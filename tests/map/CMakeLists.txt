semexp_test(test_map SOURCES fusion_test.cc integrator_test.cc map_change_test.cc map_io_test.cc
            map_log_test.cc
            LIBS semexp_map semexp_io PkgConfig::LIBZSTD)
target_include_directories(test_map PRIVATE ${PROJECT_SOURCE_DIR})

# Reads a map.ot in a process that never constructs a SemanticOcTree itself: the registration
# must come from linking the map library alone.
add_executable(semexp_read_tree_type read_tree_type.cc)
target_link_libraries(semexp_read_tree_type PRIVATE semexp_map semexp_io)
set_target_properties(semexp_read_tree_type PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
target_compile_definitions(test_map PRIVATE SEMEXP_READ_TREE_TYPE="$<TARGET_FILE:semexp_read_tree_type>")
add_dependencies(test_map semexp_read_tree_type)
