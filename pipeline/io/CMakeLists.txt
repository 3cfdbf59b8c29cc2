add_library(semexp_io STATIC flight.cc image_io.cc trajectory.cc)
target_link_libraries(semexp_io
  PUBLIC semexp_core
  PRIVATE yaml-cpp opencv_core opencv_imgproc opencv_imgcodecs PNG::PNG)
target_include_directories(semexp_io SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
semexp_warnings(semexp_io)
