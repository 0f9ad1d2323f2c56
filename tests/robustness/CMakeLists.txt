# Robustness (issue 7): attacks on marked files. The attacks and the trial are a small library
# shared by the test subset (ctest -R robustness) and the driver that writes docs/ROBUSTNESS.md
# (tests/robustness/run_robustness.sh).
add_library(knotmark_robustness_attacks STATIC attacks.cpp trial.cpp)
target_link_libraries(knotmark_robustness_attacks PUBLIC knotmark::knotmark)
target_include_directories(knotmark_robustness_attacks PUBLIC ${PROJECT_SOURCE_DIR}/lib/src ${CMAKE_CURRENT_SOURCE_DIR})
knotmark_link_occt(knotmark_robustness_attacks PRIVATE)
knotmark_warnings(knotmark_robustness_attacks)

add_executable(knotmark_robustness robustness_driver.cpp)
set_target_properties(knotmark_robustness PROPERTIES OUTPUT_NAME knotmark-robustness)
target_link_libraries(knotmark_robustness PRIVATE knotmark_robustness_attacks)
knotmark_link_occt(knotmark_robustness PRIVATE)
knotmark_warnings(knotmark_robustness)

knotmark_test(robustness_tests PREFIX "robustness." SOURCES robustness_test.cpp LIBS knotmark_robustness_attacks)
target_compile_definitions(robustness_tests PRIVATE KNOTMARK_SAMPLE_MODEL="$<TARGET_FILE:knotmark_sample_model>")
add_dependencies(robustness_tests knotmark_sample_model)

# Diagnostic: which cover primitives a suspect lacks, and the suspect's nets near them.
add_executable(knotmark_probe probe.cpp)
set_target_properties(knotmark_probe PROPERTIES OUTPUT_NAME knotmark-probe)
target_link_libraries(knotmark_probe PRIVATE knotmark_robustness_attacks)
knotmark_link_occt(knotmark_probe PRIVATE)
knotmark_warnings(knotmark_probe)
