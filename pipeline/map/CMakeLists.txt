# The semantic OctoMap. Its tree type registers itself at static initialisation, which a plain
# static link drops from executables that never name the type (e.g. a reader going through
# AbstractOcTree::read). So the archive is semexp_map_static and every consumer links the
# interface target semexp_map, which pulls it in whole; keep it small (no stage logic).
add_library(semexp_map_static STATIC semantic_octree.cc fusion.cc integrator.cc map_change.cc
  map_io.cc)
target_link_libraries(semexp_map_static PUBLIC semexp_core semexp_cloud ${OCTOMAP_LIBRARIES}
  Threads::Threads)
target_include_directories(semexp_map_static SYSTEM PUBLIC ${OCTOMAP_INCLUDE_DIRS})
semexp_warnings(semexp_map_static)

add_library(semexp_map INTERFACE)
target_link_libraries(semexp_map INTERFACE "$<LINK_LIBRARY:WHOLE_ARCHIVE,semexp_map_static>")

# semexp-fuse's stage logic.
add_library(semexp_fuse STATIC fuse.cc)
target_link_libraries(semexp_fuse PUBLIC semexp_map semexp_app semexp_cloud)
semexp_warnings(semexp_fuse)
