# The STEP layer. The Part 21 text side (scanner, B-spline views and formatter, splice writer,
# atomic output) includes no OCCT header, so it is also compiled into the fuzz target alone.
set(KNOTMARK_STEP_TEXT_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/part21.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/bspline_entity.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/splice.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/atomic_file.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/references.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/placement_entity.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/input_check.cpp
  CACHE INTERNAL "OCCT-free sources of the STEP layer")
target_sources(knotmark_knotmark PRIVATE ${KNOTMARK_STEP_TEXT_SOURCES})

# The OCCT side: reading STEP into shapes, and the file-level pipeline that marks both, by stage
# (docs/pipeline.md): load, which primitives are spliceable, inspect, one marking attempt, the
# embed loop and its publication, the suspect and extraction, and verify's STEP side (its slots
# and face entity ids; the comparison itself is in brep).
target_sources(knotmark_knotmark PRIVATE
  occt_reader.cpp
  mark_text.cpp
  load.cpp
  spliceable.cpp
  inspect.cpp
  mark_attempt.cpp
  embed_file.cpp
  suspect.cpp
  verify.cpp)
target_link_libraries(knotmark_knotmark PRIVATE PkgConfig::sodium)

# The XDE half of the reader and writer (xde_module.cpp), a module loaded with dlopen only when
# a document is read or written, so that other programs do not map XDE's 48 shared libraries
# (occt_reader.h, XdeReadCall). occt_reader.cpp finds it in the build tree or where it is installed.
add_library(knotmark_xde MODULE xde_module.cpp)
set_target_properties(knotmark_xde PROPERTIES OUTPUT_NAME knotmark_xde CXX_VISIBILITY_PRESET hidden)
target_include_directories(knotmark_xde PRIVATE ${PROJECT_SOURCE_DIR}/lib/src ${PROJECT_SOURCE_DIR}/lib/include
                           ${PROJECT_BINARY_DIR}/lib/include)
knotmark_link_occt(knotmark_xde PRIVATE)
knotmark_warnings(knotmark_xde)
add_dependencies(knotmark_knotmark knotmark_xde)
# Where occt_reader.cpp looks for the module: the build tree's, and the installed one relative to
# the installed program (bin/ → lib/knotmark/), so that an installed tree can move.
file(RELATIVE_PATH xde_from_bindir ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR}/knotmark)
set_source_files_properties(occt_reader.cpp TARGET_DIRECTORY knotmark_knotmark PROPERTIES COMPILE_DEFINITIONS
  "KNOTMARK_BUILD_DIR=\"${PROJECT_BINARY_DIR}\";KNOTMARK_XDE_MODULE_BUILD=\"$<TARGET_FILE:knotmark_xde>\";KNOTMARK_XDE_MODULE_NAME=\"$<TARGET_FILE_NAME:knotmark_xde>\";KNOTMARK_XDE_MODULE_FROM_BINDIR=\"${xde_from_bindir}/$<TARGET_FILE_NAME:knotmark_xde>\";KNOTMARK_XDE_MODULE_INSTALLED=\"${CMAKE_INSTALL_FULL_LIBDIR}/knotmark/$<TARGET_FILE_NAME:knotmark_xde>\"")
target_link_libraries(knotmark_knotmark PUBLIC ${CMAKE_DL_LIBS})
