# Installs the project into a temporary prefix, moves it, and builds samples/consumer against it
# with find_package(knotmark), as a user of the package would; then runs the installed knotmark.
add_test(NAME install.find_package_consumer
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}/samples/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer
    -DSAMPLE_MODEL=$<TARGET_FILE:knotmark_sample_model>
    -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.cmake)
set_tests_properties(install.find_package_consumer PROPERTIES TIMEOUT 900)
