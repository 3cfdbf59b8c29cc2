semexp_test(test_stages SOURCES simulate_test.cc LIBS semexp_db)
target_include_directories(test_stages PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(test_stages semexp-simulate)
