# Benchmarks and measurement helpers (docs/PERFORMANCE.md); none of them is a test.
find_package(benchmark REQUIRED)

# knotmark_tool(<target> <source> [OCCT] [LIBS ...]): one measurement program, its file named
# after the target with dashes (knotmark_face_area -> knotmark-face-area).
function(knotmark_tool target source)
  cmake_parse_arguments(T "OCCT" "" "LIBS" ${ARGN})
  add_executable(${target} ${source})
  string(REPLACE "_" "-" output_name ${target})
  set_target_properties(${target} PROPERTIES OUTPUT_NAME ${output_name})
  if(T_LIBS)
    target_link_libraries(${target} PRIVATE ${T_LIBS})
  endif()
  if(T_OCCT)
    knotmark_link_occt(${target} PRIVATE)
  endif()
  knotmark_warnings(${target})
endfunction()

# Google Benchmark of the pure core: reparameterize, fit_map, map_pcurve, codec.
knotmark_tool(knotmark_core_bench core_bench.cpp LIBS knotmark::core benchmark::benchmark)

# The baseline process of run_performance.sh: OCCT read + transfer only.
knotmark_tool(knotmark_baseline_read baseline_read.cpp OCCT)

# CSV data of docs/figure/reparameterization.png (docs/figure/make_figure.py).
knotmark_tool(knotmark_figure_data figure_data.cpp LIBS knotmark::core)

# Phase timings of one embed through the public API (docs/PERFORMANCE.md, "Where embed spends").
knotmark_tool(knotmark_embed_profile embed_profile.cpp OCCT LIBS knotmark::knotmark)

# Edge tolerances of OCCT's read of a file, cover against marked copy (docs/pipeline.md).
knotmark_tool(knotmark_reread_tolerances reread_tolerances.cpp OCCT)

# Discovery decisions of a file (slots, skip reasons, record digests), for before/after diffs.
knotmark_tool(knotmark_survey_dump survey_dump.cpp OCCT LIBS knotmark::knotmark)

# knotmark-reread-topology ORIGINAL MARKED: faces whose edge count differs after OCCT's read.
knotmark_tool(knotmark_reread_topology reread_topology.cpp OCCT)

# One face's area, cover against marked copy: BRepGProp and an independent quadrature (docs/brep.md).
knotmark_tool(knotmark_face_area face_area.cpp OCCT LIBS knotmark::knotmark)
# It also integrates check_mark's measurement copy (lib/src/brep/refine_pcurves.h).
target_include_directories(knotmark_face_area PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)

# LD_PRELOAD library: how many pcurves OCCT's reader drops and projects anew (pcurve_spy.cpp).
add_library(knotmark_pcurve_spy SHARED pcurve_spy.cpp)
set_target_properties(knotmark_pcurve_spy PROPERTIES OUTPUT_NAME knotmark-pcurve-spy)
knotmark_link_occt(knotmark_pcurve_spy PRIVATE)
target_link_libraries(knotmark_pcurve_spy PRIVATE ${CMAKE_DL_LIBS})
knotmark_warnings(knotmark_pcurve_spy)
