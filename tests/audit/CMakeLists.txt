semexp_test(test_audit SOURCES grid_text_test.cc flips_test.cc voxel_test.cc truth_plot_test.cc
            LIBS semexp_audit)
target_include_directories(test_audit PRIVATE ${PROJECT_SOURCE_DIR})

