# Tests of the step layer. step_text_tests covers the OCCT-free text side (scanner, B-spline
# views and formatter, splice writer, atomic output, fuzz smoke run); it compiles those sources
# itself so that it does not wait for the OCCT layers to build. Test names get the prefix
# "step." so that `ctest -R step` selects them.
set(step_text_test_sources
  part21_test.cpp bspline_entity_test.cpp placement_entity_test.cpp splice_test.cpp atomic_file_test.cpp fuzz_smoke_test.cpp input_check_test.cpp
  corpus_text_test.cpp fuzz/fuzz_one.cpp ${KNOTMARK_STEP_TEXT_SOURCES})
add_executable(step_text_tests ${step_text_test_sources})
target_link_libraries(step_text_tests PRIVATE knotmark::core GTest::gtest GTest::gtest_main)
target_include_directories(step_text_tests PRIVATE ${PROJECT_SOURCE_DIR}/lib/src ${PROJECT_SOURCE_DIR}/tests
                           ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(step_text_tests PRIVATE KNOTMARK_CORPUS_DIR="${KNOTMARK_CORPUS_DIR}"
                           KNOTMARK_CATALOG="${KNOTMARK_CORPUS_DIR}/../catalog.tsv")
knotmark_warnings(step_text_tests)
gtest_discover_tests(step_text_tests DISCOVERY_TIMEOUT 60 TEST_PREFIX "step.")
# The libFuzzer target (tests/step/fuzz) is added by the top CMakeLists.txt under
# KNOTMARK_BUILD_FUZZERS, so that it builds without the rest of the test suite.

# The file-level pipeline on every corpus file, one CTest entry per file.
knotmark_test(step_pipeline_tests PREFIX "step." SOURCES pipeline_corpus_test.cpp LIBS knotmark::knotmark)

# Per-face verdicts of compare_geometry on the generated sample (and one corpus file, skipped
# without the corpus).
knotmark_test(step_faces_tests PREFIX "step." SOURCES faces_test.cpp LIBS knotmark::knotmark)
target_compile_definitions(step_faces_tests PRIVATE KNOTMARK_SAMPLE_MODEL="$<TARGET_FILE:knotmark_sample_model>")
add_dependencies(step_faces_tests knotmark_sample_model)

# Wet paper: slots of faces that fail the exactness check when marked are left unmarked (a test
# hook forces the failure on the generated sample; two corpus files with real keys, skipped
# without the corpus).
knotmark_test(step_wet_paper_tests PREFIX "step." SOURCES wet_paper_test.cpp LIBS knotmark::knotmark)
target_compile_definitions(step_wet_paper_tests PRIVATE KNOTMARK_SAMPLE_MODEL="$<TARGET_FILE:knotmark_sample_model>")
add_dependencies(step_wet_paper_tests knotmark_sample_model)
knotmark_test(step_pcurve_tests PREFIX "step." SOURCES pcurve_test.cpp LIBS knotmark::knotmark)
target_compile_definitions(step_pcurve_tests PRIVATE KNOTMARK_SAMPLE_MODEL="$<TARGET_FILE:knotmark_sample_model>")
add_dependencies(step_pcurve_tests knotmark_sample_model)

# Embed's re-read of its output: from memory as from the file, and the same output whether it ran
# beside the check or after it (KNOTMARK_THREADS); two corpus files skipped without the corpus.
knotmark_test(step_reread_tests PREFIX "step." SOURCES reread_test.cpp LIBS knotmark::knotmark)
target_compile_definitions(step_reread_tests PRIVATE KNOTMARK_SAMPLE_MODEL="$<TARGET_FILE:knotmark_sample_model>")
add_dependencies(step_reread_tests knotmark_sample_model)

# The library's file functions on text that would crash OCCT's reader (the generated sample, edited).
knotmark_test(step_hostile_tests PREFIX "step." SOURCES hostile_input_test.cpp LIBS knotmark::knotmark)
target_compile_definitions(step_hostile_tests PRIVATE KNOTMARK_SAMPLE_MODEL="$<TARGET_FILE:knotmark_sample_model>")
add_dependencies(step_hostile_tests knotmark_sample_model)
