# semexp-report: Table 4, comparison plots and index.html over many runs.
add_library(semexp_report STATIC run_data.cc stats.cc claims.cc table4.cc figures.cc calibration_figures.cc
            sweep_figures.cc variants.cc viewer_page.cc html.cc)
target_link_libraries(semexp_report
  PUBLIC semexp_app semexp_db semexp_io semexp_plot semexp_audit
  PRIVATE nlohmann_json::nlohmann_json)
semexp_warnings(semexp_report)
