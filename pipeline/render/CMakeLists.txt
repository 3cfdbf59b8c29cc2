# Offscreen OpenGL through OSMesa. Do not link OpenGL::GL beside it: libOSMesa exports the GL API.
add_library(semexp_render STATIC renderer.cc)
target_link_libraries(semexp_render PUBLIC semexp_core PRIVATE PkgConfig::OSMESA)
semexp_warnings(semexp_render)
