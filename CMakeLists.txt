cmake_minimum_required(VERSION 3.21)
project(knotmark VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Shape-preserving keyed watermarks in STEP B-spline models")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(KnotmarkWarnings)
include(KnotmarkOcct)
include(KnotmarkHeaderOnly)

option(KNOTMARK_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(KNOTMARK_INSTALL "Generate the install target" ${PROJECT_IS_TOP_LEVEL})
option(KNOTMARK_BUILD_BENCHMARKS "Build the benchmarks (needs Google Benchmark)" ${PROJECT_IS_TOP_LEVEL})
option(KNOTMARK_BUILD_FUZZERS "Build the libFuzzer targets (needs clang)" OFF)

add_subdirectory(lib)
add_subdirectory(app)
add_subdirectory(samples/model)

if(KNOTMARK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# The STEP text fuzzer builds on its own (clang only), with or without the test suite.
if(KNOTMARK_BUILD_FUZZERS)
  add_subdirectory(tests/step/fuzz)
endif()
# The manifest fuzzer likewise.
if(KNOTMARK_BUILD_FUZZERS)
  add_subdirectory(tests/app/fuzz)
endif()

if(KNOTMARK_INSTALL)
  include(KnotmarkInstall)
endif()
