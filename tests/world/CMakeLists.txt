semexp_test(test_world SOURCES world_test.cc LIBS semexp_world)
target_include_directories(test_world PRIVATE ${PROJECT_SOURCE_DIR})
