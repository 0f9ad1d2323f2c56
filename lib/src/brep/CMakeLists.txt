# The OCCT boundary for shapes: primitives, order, applying and reading maps, checks, and
# verify's comparison of a suspect's nets and faces with the cover's record.
target_sources(knotmark_knotmark PRIVATE
  occt_guard.cpp
  primitives.cpp
  candidates.cpp
  eligibility.cpp
  slot_order.cpp
  parallel.cpp
  fingerprint.cpp
  nurbs_convert.cpp
  embed.cpp
  match.cpp
  face_print.cpp
  similarity.cpp
  extract.cpp
  check.cpp
  refine_pcurves.cpp
  quadrature.cpp
  heal_check.cpp
  record_extras.cpp
  carry_over.cpp
  instance_frames.cpp
  compare_nets.cpp
  compare_faces.cpp
  compare_geometry.cpp)
# Fingerprints hash control nets with BLAKE2b (crypto_generichash).
target_link_libraries(knotmark_knotmark PRIVATE PkgConfig::sodium)
# Gauss–Legendre nodes for the check's paired quadrature (Boost.Math, header-only; build-only use).
find_package(Boost 1.71 REQUIRED)
knotmark_header_only(knotmark_knotmark Boost::headers)
