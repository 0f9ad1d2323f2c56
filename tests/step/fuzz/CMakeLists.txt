# libFuzzer targets over the OCCT-free STEP text layer (configure with CXX=clang++ and
# -DKNOTMARK_BUILD_FUZZERS=ON; run_fuzz.sh does both). The text sources are compiled once, with
# the sanitizers, into one object library that every target links (with the pure core).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "KNOTMARK_BUILD_FUZZERS needs clang (libFuzzer); the fuzz targets are not built")
  return()
endif()
set(fuzz_flags -fsanitize=address,undefined -fno-sanitize-recover=undefined -g -O1)
add_library(knotmark_fuzz_text OBJECT ${KNOTMARK_STEP_TEXT_SOURCES})
target_include_directories(knotmark_fuzz_text PUBLIC ${PROJECT_SOURCE_DIR}/lib/include ${PROJECT_SOURCE_DIR}/lib/src
                           ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_compile_options(knotmark_fuzz_text PUBLIC ${fuzz_flags} PRIVATE -fsanitize=fuzzer-no-link)
target_link_libraries(knotmark_fuzz_text PUBLIC knotmark_core)  # the math of placements, results
knotmark_warnings(knotmark_fuzz_text)

# One fuzz target: its sources, linked with libFuzzer and the text layer. A new target is one
# call here and one name in run_fuzz.sh's list.
function(knotmark_fuzzer name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE knotmark_fuzz_text)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  knotmark_warnings(${name})
endfunction()

# Scan, typed views, formatter and splice round trip (fuzz_one.h).
knotmark_fuzzer(step_fuzz fuzz_main.cpp fuzz_one.cpp)
# The checks before OCCT reads a cover or a suspect (step/input_check.h).
knotmark_fuzzer(input_check_fuzz input_check_fuzz.cpp)
