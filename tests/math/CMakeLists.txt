# Tests of the math layer (no OCCT): `ctest -R math` selects them.
knotmark_test(math_tests PREFIX "math."
  SOURCES
    evaluate_test.cpp
    knot_vector_test.cpp
    mobius_map_test.cpp
    offset_code_test.cpp
    reparameterize_test.cpp
    fit_map_test.cpp
    roundtrip_test.cpp
    pcurve_image_test.cpp
    frame_test.cpp
    placement_move_test.cpp
    pcurve_move_test.cpp
    placement_code_test.cpp
  LIBS knotmark::core)
