# Tests of the brep layer. Every TEST is its own CTest entry (gtest_discover_tests), so the heavy
# corpus test (BrepCorpus.*) runs in parallel with the fixtures: ctest -R brep -j2.
knotmark_test(brep_tests PREFIX "brep."
  SOURCES fixtures.cpp brep_cycle.cpp brep_test.cpp corpus_test.cpp quadrature_test.cpp heal_check_test.cpp
          area_drift_test.cpp parallel_test.cpp eligibility_test.cpp candidates_test.cpp slot_order_test.cpp
  LIBS knotmark::knotmark knotmark_test_support_occt)
