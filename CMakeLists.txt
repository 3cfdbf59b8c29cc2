cmake_minimum_required(VERSION 3.25)
# C is required: PCL's io pulls VTK, whose MPI dependency needs MPI::MPI_C.
project(semexp VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  # OctoMap templates are ~7x slower in Debug; tests run in Release too.
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(SEMEXP_WERROR "Treat warnings in our own code as errors (CI)" OFF)
option(SEMEXP_BUILD_TESTS "Build the test suite" ON)
option(SEMEXP_FUZZ "Build only the libFuzzer harnesses of tests/fuzz (clang; make fuzz)" OFF)
option(SEMEXP_SANITIZE "Build everything with AddressSanitizer + UBSan (make test-asan)" OFF)
if(SEMEXP_SANITIZE)
  # Global, before any target: every library, stage and test is instrumented, so tests that spawn
  # stages run sanitized stages too. No recovery: the first UBSan report ends the process.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

include(cmake/Dependencies.cmake)
include(cmake/Warnings.cmake)

if(SEMEXP_FUZZ)
  # Everything the harnesses link is instrumented: coverage for libFuzzer, ASan and UBSan with
  # every UB report fatal (a finding, not a log line).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(pipeline)
if(SEMEXP_FUZZ)
  add_subdirectory(tests/fuzz)
else()
  add_subdirectory(stages)
  if(SEMEXP_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
  endif()
endif()
