# Annotated clouds: back-projection, label-safe downsampling, PCD I/O (binary and LZF
# binary_compressed), semexp-annotate. PCD I/O is our own (see pcd_write.cc); PCL is only used by
# tests/cloud to check compatibility.
add_library(semexp_cloud STATIC
  annotate.cc backproject.cc block_file.cc downsample.cc pcd_read.cc pcd_write.cc)
target_link_libraries(semexp_cloud PUBLIC semexp_app semexp_segmentation semexp_io)
target_link_libraries(semexp_cloud PRIVATE liblzf::liblzf)
semexp_warnings(semexp_cloud)
