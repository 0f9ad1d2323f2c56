# Sources of the codec layer (pure C++, libsodium and libfec, no OCCT).
target_sources(knotmark_core PRIVATE
  bit_stream.cpp
  codec.cpp
  cover_keys.cpp
  erasure_budget.cpp
  key.cpp
  key_file.cpp
  permutation.cpp
  reed_solomon.cpp
  sodium_init.cpp)

# Reed–Solomon from Debian's libfec (Phil Karn's codec; no pkg-config file, no CMake config).
# knotmark_core is static, so consumers of the installed package link it too: by name there.
find_path(KNOTMARK_FEC_INCLUDE_DIR fec.h REQUIRED)
find_library(KNOTMARK_FEC_LIBRARY fec REQUIRED)
target_include_directories(knotmark_core SYSTEM PRIVATE ${KNOTMARK_FEC_INCLUDE_DIR})
target_link_libraries(knotmark_core PRIVATE
  $<BUILD_INTERFACE:${KNOTMARK_FEC_LIBRARY}> $<INSTALL_INTERFACE:fec>)
