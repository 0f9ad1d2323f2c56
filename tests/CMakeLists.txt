find_package(GTest REQUIRED)
include(GoogleTest)

# The shared corpus of real STEP files, when present beside the checkout (tests skip without it).
get_filename_component(KNOTMARK_CORPUS_DIR "${PROJECT_SOURCE_DIR}/../shared/corpus/files" ABSOLUTE)

# knotmark_test(name [PREFIX p] SOURCES ... LIBS ...): one GoogleTest executable registered with
# CTest; PREFIX (e.g. "math.") is put before every discovered test name, so `ctest -R math` works.
function(knotmark_test name)
  cmake_parse_arguments(arg "" "PREFIX" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${arg_SOURCES})
  target_link_libraries(${name} PRIVATE ${arg_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/lib/src ${PROJECT_SOURCE_DIR}/tests
                             ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE KNOTMARK_CORPUS_DIR="${KNOTMARK_CORPUS_DIR}")
  knotmark_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_PREFIX "${arg_PREFIX}")
endfunction()

add_subdirectory(support)
add_subdirectory(math)
add_subdirectory(codec)
add_subdirectory(brep)
add_subdirectory(step)
add_subdirectory(registry)
add_subdirectory(app)
add_subdirectory(robustness)
add_subdirectory(install)
if(KNOTMARK_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
