include(CMakePackageConfigHelpers)

install(TARGETS knotmark_core knotmark_knotmark EXPORT knotmarkTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS knotmark_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# Loaded at run time by the reader for XDE documents (lib/src/step/occt_reader.cpp).
install(TARGETS knotmark_xde LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/knotmark)
# The headers only: version.h.in is configured into the build tree's version.h, installed below.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/lib/include/knotmark
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
install(FILES ${PROJECT_BINARY_DIR}/lib/include/knotmark/version.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/knotmark)

set(config_dir ${CMAKE_INSTALL_LIBDIR}/cmake/knotmark)
install(EXPORT knotmarkTargets NAMESPACE knotmark:: DESTINATION ${config_dir})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/knotmarkConfig.cmake.in
  ${PROJECT_BINARY_DIR}/knotmarkConfig.cmake INSTALL_DESTINATION ${config_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/knotmarkConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
# FindFEC.cmake goes beside the config, which uses it to find libfec for knotmark::core.
install(FILES ${PROJECT_BINARY_DIR}/knotmarkConfig.cmake
              ${PROJECT_BINARY_DIR}/knotmarkConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/FindFEC.cmake
        DESTINATION ${config_dir})
