# The stage runner every semexp-<stage> main uses: CLI (CLI11 + YAML config), run.db recording,
# error reporting and exit codes (DESIGN §3).
add_library(semexp_app STATIC cli.cc recorded.cc records.cc stage.cc)
target_link_libraries(semexp_app
  PUBLIC semexp_core semexp_db semexp_io CLI11::CLI11
  PRIVATE yaml-cpp)
target_compile_definitions(semexp_app PRIVATE SEMEXP_VERSION="${PROJECT_VERSION}")
semexp_warnings(semexp_app)

# Experiments as data (schemas/experiment.md) and the make / JSON generators of semexp-experiment.
add_library(semexp_experiment STATIC experiment.cc)
target_link_libraries(semexp_experiment PUBLIC semexp_app PRIVATE yaml-cpp nlohmann_json::nlohmann_json)
semexp_warnings(semexp_experiment)
