# Annotated clouds: back-projection of depth with its segmentation, label-safe downsampling.
# Their PCD files are pipeline/io's.
add_library(semexp_cloud STATIC backproject.cc downsample.cc)
target_link_libraries(semexp_cloud PUBLIC semexp_core semexp_segmentation)
semexp_warnings(semexp_cloud)
