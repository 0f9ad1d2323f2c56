# Finds Debian's libfec (Phil Karn's Reed–Solomon codec), which ships neither a pkg-config file
# nor a CMake config, and defines the imported target FEC::fec. Used by the build and, installed
# beside knotmarkConfig.cmake, by consumers of the static knotmark::core, which must link it too.
find_path(FEC_INCLUDE_DIR fec.h)
find_library(FEC_LIBRARY fec)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(FEC REQUIRED_VARS FEC_LIBRARY FEC_INCLUDE_DIR)
if(FEC_FOUND AND NOT TARGET FEC::fec)
  add_library(FEC::fec UNKNOWN IMPORTED)
  set_target_properties(FEC::fec PROPERTIES IMPORTED_LOCATION "${FEC_LIBRARY}"
                        INTERFACE_INCLUDE_DIRECTORIES "${FEC_INCLUDE_DIR}")
endif()
mark_as_advanced(FEC_INCLUDE_DIR FEC_LIBRARY)
