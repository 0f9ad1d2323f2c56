# Tests of the codec layer.
knotmark_test(codec_tests PREFIX "codec."
  SOURCES bit_stream_test.cpp codec_test.cpp damage_test.cpp key_test.cpp permutation_test.cpp
          reed_solomon_test.cpp erasure_budget_test.cpp settings_test.cpp
  LIBS knotmark::core)
