# ROS 2 bags without ROS: rosbag2 metadata.yaml, .db3 (SQLite) and .mcap storage, CDR
# messages, TF chains, and the import into a flight (schemas/import_rosbag2.md).
find_package(PkgConfig REQUIRED)
pkg_check_modules(SEMEXP_LZ4 REQUIRED IMPORTED_TARGET liblz4)
pkg_check_modules(SEMEXP_ZSTD REQUIRED IMPORTED_TARGET libzstd)
find_package(ZLIB REQUIRED)  # crc32 of MCAP chunks

add_library(semexp_rosbag2 STATIC
  bag.cc cdr.cc db3.cc mcap.cc messages.cc metadata.cc rosbag2_import.cc tf.cc)
target_link_libraries(semexp_rosbag2
  PUBLIC semexp_core semexp_app semexp_io CLI11::CLI11
  PRIVATE semexp_import_common yaml-cpp SQLite::SQLite3 PkgConfig::SEMEXP_LZ4 PkgConfig::SEMEXP_ZSTD
    ZLIB::ZLIB)
semexp_warnings(semexp_rosbag2)
