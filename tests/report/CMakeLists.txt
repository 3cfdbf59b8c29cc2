semexp_test(test_report SOURCES stats_test.cc claims_test.cc variants_test.cc LIBS semexp_report)
target_include_directories(test_report PRIVATE ${PROJECT_SOURCE_DIR})
