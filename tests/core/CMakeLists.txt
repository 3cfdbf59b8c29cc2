semexp_test(test_core SOURCES core_test.cc LIBS semexp_core)
target_include_directories(test_core PRIVATE ${PROJECT_SOURCE_DIR})
