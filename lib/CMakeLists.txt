find_package(PkgConfig REQUIRED)
pkg_check_modules(sodium REQUIRED IMPORTED_TARGET libsodium)
find_package(SQLite3 REQUIRED)
# libfec, for the codec's Reed–Solomon; knotmark_core is static, so the exported link interface
# names FEC::fec, which knotmarkConfig.cmake finds again for consumers.
find_package(FEC REQUIRED)
configure_file(include/knotmark/version.h.in ${CMAKE_CURRENT_BINARY_DIR}/include/knotmark/version.h @ONLY)

# knotmark::core: math and codec, pure C++ (no OCCT header).
add_library(knotmark_core src/result.cpp)
add_library(knotmark::core ALIAS knotmark_core)
set_target_properties(knotmark_core PROPERTIES OUTPUT_NAME knotmark_core EXPORT_NAME core
                      POSITION_INDEPENDENT_CODE ON)
target_include_directories(knotmark_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(knotmark_core PRIVATE PkgConfig::sodium)
# The public headers use std::span and other C++20: a consumer gets the standard with the target.
target_compile_features(knotmark_core PUBLIC cxx_std_20)
knotmark_warnings(knotmark_core)

# knotmark::knotmark: everything, with the OCCT and SQLite layers.
add_library(knotmark_knotmark)
add_library(knotmark::knotmark ALIAS knotmark_knotmark)
set_target_properties(knotmark_knotmark PROPERTIES OUTPUT_NAME knotmark EXPORT_NAME knotmark
                      POSITION_INDEPENDENT_CODE ON)
target_include_directories(knotmark_knotmark PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(knotmark_knotmark PUBLIC knotmark_core PRIVATE SQLite::SQLite3)
knotmark_link_occt(knotmark_knotmark PUBLIC)
knotmark_warnings(knotmark_knotmark)

# Each layer lists its own sources (no GLOB).
add_subdirectory(src/math)
add_subdirectory(src/codec)
add_subdirectory(src/brep)
add_subdirectory(src/step)
add_subdirectory(src/registry)
