# The semantic OctoMap: node and tree type, fusion rules, the integrator. Its tree type registers
# itself at static initialisation, which a plain static link drops from executables that never
# name the type (e.g. a reader going through AbstractOcTree::read). So the archive is
# semexp_map_static and every consumer links the interface target semexp_map, which pulls it in
# whole; keep it small.
add_library(semexp_map_static STATIC semantic_octree.cc fusion.cc integrator.cc grid_ray_avx2.cc
  map_change.cc)
target_link_libraries(semexp_map_static PUBLIC semexp_core semexp_cloud ${OCTOMAP_LIBRARIES}
  Threads::Threads)
target_include_directories(semexp_map_static SYSTEM PUBLIC ${OCTOMAP_INCLUDE_DIRS})
semexp_warnings(semexp_map_static)

add_library(semexp_map INTERFACE)
target_link_libraries(semexp_map INTERFACE "$<LINK_LIBRARY:WHOLE_ARCHIVE,semexp_map_static>")
