# libFuzzer target over the batch manifest parser and the terminal escapes (configure with
# CXX=clang++ and -DKNOTMARK_BUILD_FUZZERS=ON; run_fuzz.sh does both).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "KNOTMARK_BUILD_FUZZERS needs clang (libFuzzer); manifest_fuzz is not built")
  return()
endif()
find_package(Boost REQUIRED)
add_executable(manifest_fuzz manifest_fuzz.cpp ${PROJECT_SOURCE_DIR}/app/manifest.cpp
               ${PROJECT_SOURCE_DIR}/app/terminal.cpp ${PROJECT_SOURCE_DIR}/lib/src/result.cpp)
target_include_directories(manifest_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/lib/include ${PROJECT_SOURCE_DIR}/app)
target_link_libraries(manifest_fuzz PRIVATE Boost::headers)
target_compile_options(manifest_fuzz PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -g -O1)
target_link_options(manifest_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
knotmark_warnings(manifest_fuzz)
