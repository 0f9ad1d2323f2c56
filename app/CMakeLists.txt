find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Boost REQUIRED)

# The command line's text handling without OCCT: the app tests and the manifest fuzzer use it too.
add_library(knotmark_app_text STATIC manifest.cpp output_check.cpp terminal.cpp)
target_include_directories(knotmark_app_text PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(knotmark_app_text PUBLIC knotmark::core PRIVATE Boost::headers)
knotmark_warnings(knotmark_app_text)

add_executable(knotmark_cli
  main.cpp
  cli.cpp
  options.cpp
  payload.cpp
  find_mark.cpp
  keygen.cpp
  inspect.cpp
  embed.cpp
  extract.cpp
  verify.cpp
  batch.cpp)
set_target_properties(knotmark_cli PROPERTIES OUTPUT_NAME knotmark)
target_link_libraries(knotmark_cli PRIVATE knotmark_app_text knotmark::knotmark CLI11::CLI11 nlohmann_json::nlohmann_json Boost::headers)
knotmark_warnings(knotmark_cli)
