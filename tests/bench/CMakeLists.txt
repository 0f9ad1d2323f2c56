# Benchmarks and measurement helpers (docs/PERFORMANCE.md); none of them is a test.
find_package(benchmark REQUIRED)

# Google Benchmark of the pure core: reparameterize, fit_map, map_pcurve, codec.
add_executable(knotmark_core_bench core_bench.cpp)
set_target_properties(knotmark_core_bench PROPERTIES OUTPUT_NAME knotmark-core-bench)
target_link_libraries(knotmark_core_bench PRIVATE knotmark::core benchmark::benchmark)
knotmark_warnings(knotmark_core_bench)

# The baseline process of run_performance.sh: OCCT read + transfer only.
add_executable(knotmark_baseline_read baseline_read.cpp)
set_target_properties(knotmark_baseline_read PROPERTIES OUTPUT_NAME knotmark-baseline-read)
knotmark_link_occt(knotmark_baseline_read PRIVATE)
knotmark_warnings(knotmark_baseline_read)

# CSV data of docs/figure/reparameterization.png (docs/figure/make_figure.py).
add_executable(knotmark_figure_data figure_data.cpp)
set_target_properties(knotmark_figure_data PROPERTIES OUTPUT_NAME knotmark-figure-data)
target_link_libraries(knotmark_figure_data PRIVATE knotmark::core)
knotmark_warnings(knotmark_figure_data)

# Phase timings of one embed through the public API (docs/PERFORMANCE.md, "Where embed spends").
add_executable(knotmark_embed_profile embed_profile.cpp)
set_target_properties(knotmark_embed_profile PROPERTIES OUTPUT_NAME knotmark-embed-profile)
target_link_libraries(knotmark_embed_profile PRIVATE knotmark::knotmark)
knotmark_link_occt(knotmark_embed_profile PRIVATE)
knotmark_warnings(knotmark_embed_profile)

# Edge tolerances of OCCT's read of a file, cover against marked copy (docs/pipeline.md).
add_executable(knotmark_reread_tolerances reread_tolerances.cpp)
set_target_properties(knotmark_reread_tolerances PROPERTIES OUTPUT_NAME knotmark-reread-tolerances)
knotmark_link_occt(knotmark_reread_tolerances PRIVATE)
knotmark_warnings(knotmark_reread_tolerances)

# Discovery decisions of a file (slots, skip reasons, record digests), for before/after diffs.
add_executable(knotmark_survey_dump survey_dump.cpp)
set_target_properties(knotmark_survey_dump PROPERTIES OUTPUT_NAME knotmark-survey-dump)
target_link_libraries(knotmark_survey_dump PRIVATE knotmark::knotmark)
knotmark_link_occt(knotmark_survey_dump PRIVATE)
knotmark_warnings(knotmark_survey_dump)

# knotmark-reread-topology ORIGINAL MARKED: faces whose edge count differs after OCCT's read.
add_executable(knotmark_reread_topology reread_topology.cpp)
set_target_properties(knotmark_reread_topology PROPERTIES OUTPUT_NAME knotmark-reread-topology)
knotmark_link_occt(knotmark_reread_topology PRIVATE)
knotmark_warnings(knotmark_reread_topology)

# One face's area, cover against marked copy: BRepGProp and an independent quadrature (docs/brep.md).
add_executable(knotmark_face_area face_area.cpp)
set_target_properties(knotmark_face_area PROPERTIES OUTPUT_NAME knotmark-face-area)
target_link_libraries(knotmark_face_area PRIVATE knotmark::knotmark)
knotmark_link_occt(knotmark_face_area PRIVATE)
knotmark_warnings(knotmark_face_area)
