# Header-only libraries used inside the static library: their include directories and
# definitions only, privately, so that the exported link interface does not name them and a
# consumer of the installed package need not find them. Read here, where the imported targets
# are visible (they are local to the directory that found them).
function(knotmark_header_only target)
  foreach(dependency IN LISTS ARGN)
    get_target_property(include_dirs ${dependency} INTERFACE_INCLUDE_DIRECTORIES)
    get_target_property(definitions ${dependency} INTERFACE_COMPILE_DEFINITIONS)
    if(include_dirs)
      target_include_directories(${target} SYSTEM PRIVATE ${include_dirs})
    endif()
    if(definitions)
      target_compile_definitions(${target} PRIVATE ${definitions})
    endif()
  endforeach()
endfunction()
