semexp_test(test_metrics SOURCES voxel_counts_test.cc ground_truth_test.cc map_metrics_test.cc
            LIBS semexp_metrics)
target_include_directories(test_metrics PRIVATE ${PROJECT_SOURCE_DIR})
