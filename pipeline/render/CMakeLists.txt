# Offscreen OpenGL through OSMesa (do not link OpenGL::GL beside it: libOSMesa exports the GL
# API), and the scenes of the figures: map voxels, paths, viewpoints, camera framing.
add_library(semexp_render STATIC renderer.cc scene.cc view.cc)
target_link_libraries(semexp_render PUBLIC semexp_core semexp_map PRIVATE PkgConfig::OSMESA)
semexp_warnings(semexp_render)
