# Sources of the math layer (pure C++, no OCCT).
target_sources(knotmark_core PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/knot_vector.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/mobius_map.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/offset_code.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/reparameterize.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/least_squares.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/fit_map.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/pcurve_image.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/frame.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/placement_move.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/pcurve_move.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/placement_code.cpp)
