# The benchmarks (docs/performance.md): built and run by `make bench` only (EXCLUDE_FROM_ALL, no ctest entry), so
# the default build and `make test` never pay for them and carry no timing assertions.
add_executable(semexp_bench EXCLUDE_FROM_ALL bench.cc)
target_link_libraries(semexp_bench PRIVATE semexp_stage_explore semexp_stage_fuse semexp_app semexp_map semexp_db
                      SQLite::SQLite3 nlohmann_json::nlohmann_json CLI11::CLI11)
target_include_directories(semexp_bench PRIVATE ${PROJECT_SOURCE_DIR})
set_target_properties(semexp_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
semexp_warnings(semexp_bench)

# `cmake --build BUILD --target bench` builds the bench and the stages its inputs need.
add_custom_target(bench DEPENDS semexp_bench semexp-explore semexp-segment semexp-annotate
                  semexp-fuse semexp-replay semexp-metrics semexp-render semexp-report
                  semexp-experiment)
