semexp_test(test_segmentation
  SOURCES noise_model_test.cc onnx_test.cc synthetic_test.cc topk_test.cc
  LIBS semexp_segmentation semexp_io semexp_stage_segment)
target_include_directories(test_segmentation PRIVATE ${PROJECT_SOURCE_DIR})
