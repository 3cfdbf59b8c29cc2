semexp_test(test_plot SOURCES plot_test.cc LIBS semexp_plot semexp_io)
target_include_directories(test_plot PRIVATE ${PROJECT_SOURCE_DIR})
