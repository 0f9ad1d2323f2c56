# Helpers shared by the tests. The OCCT-free ones are headers (temp_dir.h, seed.h, seeded_key.h),
# found through the tests folder on every test's include path, so that tests/math and tests/codec
# stay OCCT-free; the OCCT ones are this small library, linked by the tests that need it.
add_library(knotmark_test_support_occt STATIC step_io.cpp)
target_include_directories(knotmark_test_support_occt PUBLIC ${PROJECT_SOURCE_DIR}/tests)
knotmark_link_occt(knotmark_test_support_occt PUBLIC)
knotmark_warnings(knotmark_test_support_occt)
