# Line plots through gnuplot (docs/architecture.md): NAME.{png,svg,pdf} with their data and script.
add_library(semexp_plot STATIC plot.cc script.cc process.cc pdf.cc)
target_link_libraries(semexp_plot PUBLIC semexp_core)
semexp_warnings(semexp_plot)
