# Offscreen OpenGL through OSMesa. Do not link OpenGL::GL beside it: libOSMesa exports the GL API.
add_library(semexp_render STATIC renderer.cc)
target_link_libraries(semexp_render PUBLIC semexp_core PRIVATE PkgConfig::OSMESA)
semexp_warnings(semexp_render)

# semexp-render's stage logic: map snapshots (figures) through the renderer, metric plots
# through gnuplot.
add_library(semexp_render_stage STATIC scene.cc view.cc figures.cc plots.cc)
target_link_libraries(semexp_render_stage
  PUBLIC semexp_render semexp_map semexp_app semexp_io semexp_plot semexp_db)
semexp_warnings(semexp_render_stage)
