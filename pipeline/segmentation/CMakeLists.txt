# Per-frame semantic segmentation: the synthetic noise model and the onnx backend (OpenCV stays
# inside the .cc files). The images on disk are pipeline/io's.
add_library(semexp_segmentation STATIC
  noise_model.cc onnx_backend.cc synthetic.cc topk.cc)
target_link_libraries(semexp_segmentation
  PUBLIC semexp_core
  PRIVATE yaml-cpp opencv_core opencv_imgproc opencv_dnn)
target_include_directories(semexp_segmentation SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
semexp_warnings(semexp_segmentation)
