# Per-frame semantic segmentation (semexp-segment): the on-disk format and the synthetic, onnx
# and precomputed backends. OpenCV stays inside the .cc files.
add_library(semexp_segmentation STATIC
  noise_model.cc onnx_backend.cc precomputed.cc segment.cc segmentation_io.cc synthetic.cc
  topk.cc)
target_link_libraries(semexp_segmentation
  PUBLIC semexp_app semexp_io
  PRIVATE yaml-cpp opencv_core opencv_imgproc opencv_dnn)
target_include_directories(semexp_segmentation SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
semexp_warnings(semexp_segmentation)
