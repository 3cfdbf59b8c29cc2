# ROS 2 bag importer tests: included by tests/import/CMakeLists.txt when this file exists. The
# test writes its bags with its own CDR serializer, sqlite3 and liblz4/libzstd/zlib directly.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SEMEXP_TEST_LZ4 REQUIRED IMPORTED_TARGET liblz4)
pkg_check_modules(SEMEXP_TEST_ZSTD REQUIRED IMPORTED_TARGET libzstd)
find_package(ZLIB REQUIRED)
semexp_test(test_rosbag2
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/rosbag2_test.cc
  LIBS semexp_rosbag2 semexp_import semexp_app semexp_db semexp_io SQLite::SQLite3
    PkgConfig::SEMEXP_TEST_LZ4 PkgConfig::SEMEXP_TEST_ZSTD ZLIB::ZLIB)
target_include_directories(test_rosbag2 PRIVATE ${PROJECT_SOURCE_DIR})
