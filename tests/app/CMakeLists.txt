find_package(SQLiteCpp REQUIRED)
# End-to-end tests through the built program, on a generated sample and on corpus files.
knotmark_test(app_tests PREFIX "app." SOURCES cli_test.cpp embed_safety_test.cpp batch_test.cpp verify_faces_test.cpp verify_robust_test.cpp verify_assembly_test.cpp shape_edits.cpp run.cpp
  batch_safety_test.cpp manifest_test.cpp terminal_test.cpp
  LIBS knotmark::knotmark knotmark_app_text knotmark_robustness_attacks SQLiteCpp)
target_compile_definitions(app_tests PRIVATE
  KNOTMARK_CLI="$<TARGET_FILE:knotmark_cli>"
  KNOTMARK_SAMPLE_MODEL="$<TARGET_FILE:knotmark_sample_model>")
add_dependencies(app_tests knotmark_cli knotmark_sample_model)
