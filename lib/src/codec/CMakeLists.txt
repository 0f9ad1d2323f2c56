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
  settings.cpp
  sodium_init.cpp)

# Reed–Solomon from Debian's libfec (found in lib/CMakeLists.txt by cmake/FindFEC.cmake).
target_link_libraries(knotmark_core PRIVATE FEC::fec)
