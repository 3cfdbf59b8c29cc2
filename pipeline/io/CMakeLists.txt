add_library(semexp_io STATIC flight.cc image_io.cc trajectory.cc)
target_link_libraries(semexp_io
  PUBLIC semexp_core
  PRIVATE yaml-cpp opencv_core opencv_imgproc opencv_imgcodecs PNG::PNG)
target_include_directories(semexp_io SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
semexp_warnings(semexp_io)

# The map-state log (RUN/map/changes.log, schemas/map_log.md): its own target, so that readers
# of the log need neither OpenCV nor yaml-cpp.
add_library(semexp_map_log STATIC map_log.cc)
target_link_libraries(semexp_map_log PUBLIC semexp_map semexp_core PRIVATE PkgConfig::LIBZSTD)
semexp_warnings(semexp_map_log)
