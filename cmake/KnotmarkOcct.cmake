# Finds OCCT 7.6 for every directory of the project.
find_package(OpenCASCADE REQUIRED)
# The OCCT toolkits knotmark uses; 7.6's imported targets carry no include directory, so
# knotmark_link_occt adds OpenCASCADE_INCLUDE_DIR.
set(KNOTMARK_OCCT_LIBRARIES
  TKXDESTEP TKSTEP TKSTEP209 TKSTEPAttr TKSTEPBase TKXSBase TKXCAF TKLCAF TKCAF
  TKBO TKBool TKShHealing TKTopAlgo TKGeomAlgo TKBRep TKGeomBase TKG3d TKG2d TKMath TKernel
  TKPrim TKOffset TKIGES TKXDEIGES)

