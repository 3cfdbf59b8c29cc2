# pcl_interop_test.cc checks our PCDs against PCL itself: the only target that includes PCL.
# pcd_test.cc takes compressed files apart with liblzf.
semexp_test(test_cloud
  SOURCES backproject_test.cc downsample_test.cc pcd_test.cc pcl_interop_test.cc
  LIBS semexp_cloud semexp_io liblzf::liblzf ${PCL_LIBRARIES})
target_include_directories(test_cloud PRIVATE ${PROJECT_SOURCE_DIR})
target_include_directories(test_cloud SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(test_cloud PRIVATE ${PCL_DEFINITIONS})
